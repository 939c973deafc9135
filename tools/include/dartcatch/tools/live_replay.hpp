#pragma once
// The offline replay of a live run on the simulated cell, and the comparison of its setpoints
// with the run's: the HIL test's reference (docs/trigger.md, "HIL test"). The same scene (same
// configuration and seed) is rendered again by the renderer the simulated cameras use, at the
// times the run exposed and in the windows it read, for the triggers it processed; the frames
// it did not use are marked missing or incomplete; and the frames go through replay_frames, the
// replay engine's detector -> stereo tracker -> setpoint formation, on one thread.
#include <cstdint>
#include <optional>
#include <span>
#include <string>

#include "dartcatch/drivers/error.hpp"
#include "dartcatch/drivers/recording.hpp"
#include "dartcatch/drivers/setpoint/setpoint.hpp"
#include "dartcatch/tools/live_run.hpp"
#include "dartcatch/tools/replay_engine.hpp"
#include "dartcatch/tools/run_config.hpp"

namespace dartcatch::tools {

// How the run's frames were used, from its frame log.
struct LiveFrameUse {
  std::uint64_t triggers = 0;  // processed
  std::uint64_t used = 0, incomplete = 0, missing = 0, late = 0;
};
LiveFrameUse count_frame_use(const LiveRunRecord& record);

// The run's frame log as a recording (metadata only; the pixels are rendered on demand by
// replay_live_run): a trigger row per processed trigger (its host time as the tracker stepped
// on it), a frame row per camera for each (used: status ok with the window read; incomplete;
// missing). A frame row's t_ns is its exposure start on the trigger source's time base (the
// camera's plus the run's time shift for that trigger), which is what the live tracker took
// the measurement time from; exposure_ns is the pipeline's (µs resolution). Late frames have no
// row: their trigger's row says missing. Errors name the trigger and camera whose log is not
// what a run writes (a trigger twice, a camera missing, exposures that differ).
Result<Recording> recording_of_live_run(const RunConfig& config, const LiveRunRecord& record);

// The offline replay: `config` must be the run's (cameras: sim), `record` its record with
// nothing left unkept.
Result<ReplayResult> replay_live_run(const RunConfig& config, const LiveRunRecord& record);

// The first difference between two setpoint sequences, in words; nullopt when they are equal:
// the same count and, in order, every field bit for bit (doubles by their bits), except made_ns
// (the host time of the live hand-off, which an offline replay does not have).
std::optional<std::string> first_setpoint_difference(std::span<const setpoint::Setpoint> live,
                                                     std::span<const setpoint::Setpoint> offline);

}  // namespace dartcatch::tools
