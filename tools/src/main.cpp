// dartcatch: the command-line entry point; each subcommand lives in its own file.
#include <cstdio>
#include <string_view>
#include <vector>

#include "dartcatch/rt/runtime/allocation_probe.hpp"  // counts hot-path allocations: this file only
#include "dartcatch/tools/commands.hpp"

namespace {
constexpr const char* kUsage =
    "usage: dartcatch COMMAND [options]   (dartcatch COMMAND --help for each)\n"
    "\n"
    "Real-time stereo vision for a dart-catching robot cell.\n"
    "\n"
    "commands:\n"
    "  run        the appliance, live (default: the simulated stereo cell and robot)\n"
    "  cameras    list the GigE/USB3 Vision cameras found and the features the pipeline needs\n"
    "  record     record the configured cameras and their triggers into a recording\n"
    "  robot-sim  the robot on the CAN bus, simulated (for `run` with setpoints: can)\n"
    "  trigger    list, run and monitor the trigger sources (simulated, GPIO, USB controller)\n"
    "  latency    the latency profiler: per-stage latency of a running appliance, live; reports\n"
    "  demo       simulate a friendly and a wobbly scene, replay, evaluate, draw the hit estimates\n"
    "  sim        render a simulated stereo dart cell into a recording\n"
    "  replay     run the detector and tracker over a recording, write hit predictions\n"
    "  eval       score hit predictions against a recording's true impacts\n";
}  // namespace

int main(int argc, char** argv) {
  using namespace dartcatch::tools;
  std::vector<std::string_view> args(argv + 1, argv + argc);
  if (args.empty() || args[0] == "--help" || args[0] == "-h" || args[0] == "help") {
    std::fputs(kUsage, args.empty() ? stderr : stdout);
    return args.empty() ? 2 : 0;
  }
  const std::string_view command = args[0];
  const Args rest(args.data() + 1, args.size() - 1);
  if (command == "run") return run_run(rest);
  if (command == "cameras") return run_cameras(rest);
  if (command == "record") return run_record(rest);
  if (command == "robot-sim") return run_robot_sim(rest);
  if (command == "trigger") return run_trigger(rest);
  if (command == "latency") return run_latency(rest);
  if (command == "demo") return run_demo(rest);
  if (command == "sim") return run_sim(rest);
  if (command == "replay") return run_replay(rest);
  if (command == "eval") return run_eval(rest);
  std::fprintf(stderr, "dartcatch: unknown command '%.*s'\n\n%s", static_cast<int>(command.size()), command.data(),
               kUsage);
  return 2;
}
