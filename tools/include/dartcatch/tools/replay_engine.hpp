#pragma once
// Offline replay: runs the pipeline stages (detector -> stereo tracker) over a recording, trigger
// by trigger, exactly as the live pipeline would see the frames.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "dartcatch/drivers/error.hpp"
#include "dartcatch/drivers/recording.hpp"
#include "dartcatch/drivers/setpoint/setpoint.hpp"
#include "dartcatch/rt/stereo_tracker.hpp"
#include "dartcatch/tools/pipeline_config.hpp"
#include "dartcatch/tools/predictions.hpp"

namespace dartcatch::tools {

struct ReplayCounts {
  std::uint64_t triggers = 0;
  std::uint64_t frames = 0;             // frame rows matched to a trigger
  std::uint64_t frames_incomplete = 0;  // counted, not used as measurements
  std::uint64_t frames_missing = 0;     // a row says missing, or no row for a trigger
  std::uint64_t frames_without_trigger = 0;  // rows whose seq has no trigger: counted, not used
  std::uint64_t detections = 0;         // candidates over all used frames
  rt::StereoStats stereo{};
};

struct ReplayResult {
  std::vector<PredictionRow> predictions;
  // Per trigger, the setpoint the live tracker would send (rt::form_setpoint: the best track's
  // prediction), numbered from 0; made_ns is 0.
  std::vector<setpoint::Setpoint> setpoints;
  ReplayCounts counts;
  std::vector<ImpactRow> impacts;  // the recording's true impacts (empty without impacts.csv)
  std::string detector;            // the detector that ran ("avx512", "reference", ...)
};

// One line saying what the replay saw and produced, for the commands to print.
std::string format_replay_counts(const ReplayResult& result);

using ReplayProgress = std::function<void(std::size_t done, std::size_t total)>;
// Sees every trigger's detections (before the tracker), e.g. to measure the detector against the
// recording's truth (tools/axis_report.hpp).
using ReplayTriggerHook =
    std::function<void(const Recording& recording, const TriggerRow& trigger, std::span<const rt::CameraDetections>)>;

// May rewrite one camera's candidates before anyone sees them (a diagnostic: e.g. the true
// axis instead of the detected one, tools/axis_report.hpp).
using ReplayCandidateHook = std::function<void(const Recording& recording, const TriggerRow& trigger,
                                               std::size_t camera, std::vector<rt::Candidate>& candidates)>;

Result<ReplayResult> replay_recording(const std::filesystem::path& dir, const PipelineConfig& config,
                                      const ReplayProgress& progress = {}, const ReplayTriggerHook& hook = {},
                                      const ReplayCandidateHook& rewrite = {});

// The same over a recording's metadata whose frames come from `load` (a frame row that is not
// missing or incomplete, of camera `camera`): replay_recording loads them from the files; the
// offline replay of a live run renders them (tools/live_replay.hpp).
using FrameLoader = std::function<Result<BayerImage>(std::size_t camera, const FrameRow& row)>;
Result<ReplayResult> replay_frames(const Recording& recording, const FrameLoader& load, const PipelineConfig& config,
                                   const ReplayProgress& progress = {}, const ReplayTriggerHook& hook = {},
                                   const ReplayCandidateHook& rewrite = {});

}  // namespace dartcatch::tools
