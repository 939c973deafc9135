#pragma once
// Configuration of the live pipeline (rt/pipeline): its stages, their threads and capacities.
// Defaults are the embedded box's; `dartcatch run --config FILE` overrides them
// (docs/configuration.md).
#include <cstdint>
#include <string>
#include <vector>

#include "dartcatch/rt/detector/detector.hpp"
#include "dartcatch/rt/detector/detector_config.hpp"
#include "dartcatch/rt/runtime/realtime.hpp"
#include "dartcatch/rt/stereo_tracker.hpp"

namespace dartcatch::rt {

// Prediction-driven partial readout (docs/pipeline.md, "ROI").
struct RoiConfig {
  bool enabled = true;
  // Fixed window size: cameras move a window's offset on the fly but usually must stop
  // streaming to change its size.
  int width = 128;
  int height = 128;
  double sigma_scale = 3.0;   // the window must hold the predicted position's n-sigma ellipse
  double margin_px = 8.0;     // plus the dart's projected half length plus this
  int lost_after_frames = 2;  // windowed frames in a row without a candidate -> full frame
};

struct PairingConfig {
  // How long the tracker waits for a trigger's missing partner frame after the first one
  // arrived; then it goes on with what it has (docs/pipeline.md, "Pairing").
  std::int64_t max_wait_ns = 4'000'000;
};

struct LivePipelineConfig {
  DetectorConfig detector{};
  DetectorImplementation detector_implementation = DetectorImplementation::best;
  StereoConfig stereo{};
  RoiConfig roi{};
  PairingConfig pairing{};
  int detector_workers = 2;
  ThreadPlacement capture{"dc-capture", 80, {}};   // one such thread per camera
  ThreadPlacement detector_thread{"dc-detect", 70, {}};
  std::vector<std::vector<int>> worker_cpus;        // per worker; missing entries: detector_thread.cpus
  ThreadPlacement tracker{"dc-tracker", 75, {}};
  std::uint32_t pool_slots = 16;                    // frame slots per camera segment
  std::string shm_prefix = "/dartcatch";            // segments <prefix>-cam<N>
};

}  // namespace dartcatch::rt
