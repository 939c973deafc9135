#pragma once
// The dartcatch subcommands. Each takes its arguments (after the subcommand name) and returns
// the process exit code; usage errors print to stderr and return 2.
#include <span>
#include <string_view>

namespace dartcatch::tools {

using Args = std::span<const std::string_view>;

int run_sim(Args args);
int run_replay(Args args);
int run_eval(Args args);
int run_demo(Args args);
int run_run(Args args);
int run_cameras(Args args);
int run_record(Args args);
int run_robot_sim(Args args);
int run_trigger(Args args);
int run_latency(Args args);

}  // namespace dartcatch::tools
