// dartcatch robot-sim: the robot on the CAN bus, simulated, for a simulated cell run whose
// appliance (`dartcatch run` with setpoints: can) is another process on the same bus.
#include <signal.h>

#include <atomic>
#include <cstdio>

#include "dartcatch/tools/can_robot_sim.hpp"
#include "cli_args.hpp"
#include "dartcatch/drivers/can/socketcan.hpp"
#include "dartcatch/tools/commands.hpp"
#include "dartcatch/tools/run_config.hpp"

namespace dartcatch::tools {

namespace {

std::atomic<bool> g_stop{false};

void on_signal(int) { g_stop.store(true); }

}  // namespace

int run_robot_sim(Args args) {
  std::string config_file, interface;
  double duration = -1.0, wait_s = 30.0, period_ms = 1.0;
  ArgParser parser("dartcatch robot-sim",
                   "The robot on the CAN bus, simulated: decodes setpoints, moves a virtual board (6 g by default),\n"
                   "reports per throw whether the dart hit the moved board's bull, and answers with robot status\n"
                   "frames. Give it the same configuration as `dartcatch run` (scene and duration); it starts on\n"
                   "the appliance's sim clock frame (docs/can-protocol.md).");
  parser.option("config", &config_file, "configuration file (the appliance's; sections sim:, robot:, can:)");
  parser.option("can", &interface, "CAN interface (default: the configuration's can.interface)");
  parser.option("duration", &duration, "the appliance's run duration, s (default: the configuration's duration_s)");
  parser.option("wait", &wait_s, "wait this long for the appliance's first sim clock frame, s");
  parser.option("period-ms", &period_ms,
                "control period, ms (the board's motion is exact at any period; a setpoint takes effect at the next one)");
  if (const int code = parse_or_exit_code(parser, args); code >= 0) return code;

  RunConfig config;
  if (!config_file.empty()) {
    auto loaded = load_run_config(config_file);
    if (!loaded) {
      std::fprintf(stderr, "dartcatch robot-sim: %s\n", loaded.error().message.c_str());
      return 2;
    }
    config = std::move(*loaded);
  }
  if (!(period_ms >= 0.05 && period_ms <= 100.0)) {
    std::fprintf(stderr, "dartcatch robot-sim: --period-ms must be 0.05..100, got %g\n", period_ms);
    return 2;
  }
  if (!interface.empty()) config.can.interface = interface;
  if (duration >= 0.0) config.duration_s = duration;
  if (auto valid = validate_run_config(config); !valid) {
    std::fprintf(stderr, "dartcatch robot-sim: %s\n", valid.error().message.c_str());
    return 2;
  }
  can::SocketCanOptions options;
  options.interface = config.can.interface;
  options.receive_ids = {config.can.ids.setpoint, config.can.ids.heartbeat, config.can.ids.sim_clock};
  // Room for seconds of traffic: a robot simulator the host does not schedule for a while (seen
  // under the emulated VM) must find every frame still queued when it runs again.
  options.receive_buffer_bytes = 1 << 20;
  options.fd = config.can.fd;
  auto port = can::SocketCanPort::open(options);
  if (!port) {
    std::fprintf(stderr, "dartcatch robot-sim: %s\n", port.error().message.c_str());
    return 1;
  }
  struct sigaction action {};
  action.sa_handler = on_signal;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);

  CanRobotSimOptions o;
  o.config = config;
  o.wait_for_clock_ns = static_cast<std::int64_t>(wait_s * 1e9);
  o.period_ns = static_cast<std::int64_t>(period_ms * 1e6);
  o.stop = &g_stop;
  o.say = [](const std::string& line) {
    std::printf("robot-sim: %s\n", line.c_str());
    std::fflush(stdout);
  };
  std::printf("robot-sim: listening on %s for the appliance's scene clock\n", config.can.interface.c_str());
  std::fflush(stdout);
  auto report = run_can_robot_sim(**port, o);
  if (!report) {
    std::fprintf(stderr, "dartcatch robot-sim: %s\n", report.error().message.c_str());
    return 1;
  }
  std::printf("robot-sim: %s\n", format_catch_report(*report).c_str());
  return 0;
}

}  // namespace dartcatch::tools
