#pragma once
// One live run of the appliance on the simulated cell, from a RunConfig to its summary: what
// `dartcatch run` does, callable from tests.
#include <atomic>
#include <functional>
#include <string>
#include <vector>

#include "dartcatch/drivers/error.hpp"
#include "dartcatch/drivers/sim/sim_robot.hpp"
#include "dartcatch/tools/run_config.hpp"
#include "dartcatch/tools/run_summary.hpp"

namespace dartcatch::tools {

struct LiveRunHooks {
  const std::atomic<bool>* stop = nullptr;     // set (e.g. by a signal handler) to end the run
  std::function<void(const std::string&)> status;  // a status line every status_interval_s
  std::function<void(const std::string&)> warning;  // real-time set-up not permitted, ...
  std::function<void(const std::string&)> started;  // once, when the cell is running
};

struct LiveRunResult {
  RunSummary summary;
  std::vector<sim::ThrowOutcome> outcomes;
  std::vector<std::string> camera_report;  // the cameras' own counters in words (GigE cameras)
};

Result<LiveRunResult> run_live(const RunConfig& config, const LiveRunHooks& hooks = {});

}  // namespace dartcatch::tools
