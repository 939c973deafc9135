#pragma once
// The configuration of the estimation pipeline used by replay, demo and (later) the live run:
// one place for the defaults, so the figures in the README come from exactly these values.
#include "dartcatch/rt/detector/detector.hpp"
#include "dartcatch/rt/detector/detector_config.hpp"
#include "dartcatch/rt/stereo_tracker.hpp"

namespace dartcatch::tools {

struct PipelineConfig {
  rt::DetectorConfig detector{};
  // Which detector runs; every choice gives the same detections (only the speed differs).
  rt::DetectorImplementation detector_implementation = rt::DetectorImplementation::best;
  rt::StereoConfig stereo{};
};

}  // namespace dartcatch::tools
