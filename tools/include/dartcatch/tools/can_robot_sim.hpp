#pragma once
// The robot on the other end of the CAN bus, simulated (`dartcatch robot-sim`): decodes the
// appliance's setpoints, moves a virtual board with the simulated robot's acceleration and
// speed limits (6 g by default), judges every throw of the simulated cell against the moved
// board's bull, and answers with the robot status message. It learns when the simulated darts
// fly from the appliance's sim clock message; the throws come from the same configuration.
#include <atomic>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "dartcatch/drivers/can/can_port.hpp"
#include "dartcatch/drivers/error.hpp"
#include "dartcatch/drivers/sim/sim_robot.hpp"
#include "dartcatch/tools/run_config.hpp"

namespace dartcatch::tools {

// The simulated cell's throws for a run (live_cell.cpp): what the appliance's simulated cameras
// see and what the robot simulator judges catches against — both from the same configuration.
std::vector<sim::Throw> live_cell_throws(const RunConfig& config);

struct CanRobotSimOptions {
  RunConfig config;                               // scene (throws), robot limits, can: section
  std::int64_t wait_for_clock_ns = 30'000'000'000;  // for the appliance's first sim clock frame
  std::int64_t linger_ns = 500'000'000;           // after the last throw, before the report
  std::int64_t period_ns = 1'000'000;             // control period
  const std::atomic<bool>* stop = nullptr;        // ends the run early (SIGINT/SIGTERM)
  std::function<void(const std::string&)> say;    // progress lines (one per throw, events)
};

struct CanRobotSimReport {
  std::vector<sim::ThrowOutcome> outcomes;
  int throws_scheduled = 0;
  std::uint64_t setpoints_received = 0;
  std::uint64_t setpoints_rejected = 0;  // bad length, CRC or field
  std::uint64_t setpoints_missing = 0;   // per the alive counter
  std::uint64_t kernel_drops = 0;        // frames the kernel dropped for the socket (queue full)
  std::uint64_t heartbeats = 0;
  std::uint64_t status_sent = 0;
  int catches() const;
  int with_setpoint() const;
};

std::string format_catch_report(const CanRobotSimReport& report);

Result<CanRobotSimReport> run_can_robot_sim(can::CanPort& port, const CanRobotSimOptions& options);

}  // namespace dartcatch::tools
