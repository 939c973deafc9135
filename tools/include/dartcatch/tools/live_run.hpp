#pragma once
// One live run of the appliance on the simulated cell, from a RunConfig to its summary: what
// `dartcatch run` does, callable from tests.
#include <atomic>
#include <functional>
#include <string>
#include <vector>

#include "dartcatch/drivers/error.hpp"
#include "dartcatch/drivers/setpoint/setpoint.hpp"
#include "dartcatch/drivers/sim/sim_robot.hpp"
#include "dartcatch/rt/pipeline/frame_log.hpp"
#include "dartcatch/tools/run_config.hpp"
#include "dartcatch/tools/run_summary.hpp"

namespace dartcatch::tools {

struct LiveRunHooks {
  const std::atomic<bool>* stop = nullptr;     // set (e.g. by a signal handler) to end the run
  std::function<void(const std::string&)> status;  // a status line every status_interval_s
  std::function<void(const std::string&)> warning;  // real-time set-up not permitted, ...
  std::function<void(const std::string&)> started;  // once, when the cell is running
};

// What the run produced and what it saw, for an offline replay of the same scene
// (tools/live_replay.hpp). Kept during the run without allocation, in capacities fixed before
// it starts (from the triggers the cameras will expose on, or the duration at sim.fps: a
// setpoint per trigger, a frame-log entry per camera per trigger plus as many late ones); what
// did not fit is counted. An open-ended run keeps nothing and counts all.
struct LiveRunRecord {
  bool simulated_cell = false;  // cameras: sim, so the scene can be rendered again
  std::int64_t epoch_ns = 0;    // host time of scene time 0 (the first trigger)
  std::vector<setpoint::Setpoint> setpoints;  // as the setpoint sink was offered them, in order
  std::uint64_t setpoints_not_kept = 0;
  std::vector<rt::FrameLogEntry> frames;      // the tracker's frame log, in the order it saw them
  std::uint64_t frames_not_kept = 0;
};

struct LiveRunResult {
  RunSummary summary;
  LiveRunRecord record;
  std::vector<sim::ThrowOutcome> outcomes;
  std::vector<std::string> camera_report;  // the cameras' own counters in words (GigE cameras)
};

Result<LiveRunResult> run_live(const RunConfig& config, const LiveRunHooks& hooks = {});

}  // namespace dartcatch::tools
