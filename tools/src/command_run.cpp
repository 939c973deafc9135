// dartcatch run: the appliance, live. With no configuration: the simulated stereo cell (two
// simulated cameras on a simulated trigger line, the simulated robot) — the embedded default.
#include <algorithm>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>

#include "cli_args.hpp"
#include "dartcatch/tools/commands.hpp"
#include "dartcatch/tools/live_run.hpp"
#include "dartcatch/tools/run_config.hpp"

namespace dartcatch::tools {

namespace {

std::atomic<bool> g_stop{false};

void on_signal(int) { g_stop.store(true); }

void install_signal_handlers() {
  struct sigaction action {};
  action.sa_handler = on_signal;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

}  // namespace

int run_run(Args args) {
  std::string config_file, summary_json;
  double duration = -1.0;
  bool print_config = false;
  ArgParser parser("dartcatch run",
                   "Runs the appliance live: cameras -> detector workers -> tracker -> setpoints. Without\n"
                   "--config it runs the simulated stereo cell with the simulated robot (docs/configuration.md).");
  parser.option("config", &config_file, "configuration file (YAML subset; see deploy/dartcatch.yaml)");
  parser.option("duration", &duration,
                "stop after this many seconds (default: the configuration's duration_s; 0 = until SIGINT/SIGTERM)");
  parser.option("summary-json", &summary_json, "write the run's summary as JSON to this file at exit");
  parser.flag("print-config", &print_config, "print the configuration in effect and exit");
  if (const int code = parse_or_exit_code(parser, args); code >= 0) return code;

  RunConfig config;
  if (!config_file.empty()) {
    auto loaded = load_run_config(config_file);
    if (!loaded) {
      std::fprintf(stderr, "dartcatch run: %s\n", loaded.error().message.c_str());
      return 2;
    }
    config = std::move(*loaded);
  }
  if (duration >= 0.0) config.duration_s = duration;
  if (auto valid = validate_run_config(config); !valid) {
    std::fprintf(stderr, "dartcatch run: %s\n", valid.error().message.c_str());
    return 2;
  }
  if (print_config) {
    std::fputs(format_run_config(config).c_str(), stdout);
    return 0;
  }

  install_signal_handlers();
  const bool tty = isatty(STDOUT_FILENO) != 0;
  LiveRunHooks hooks;
  hooks.stop = &g_stop;
  hooks.warning = [](const std::string& w) { std::fprintf(stderr, "dartcatch run: warning: %s\n", w.c_str()); };
  hooks.started = [](const std::string& what) {
    std::printf("dartcatch run: %s\n", what.c_str());
    std::fflush(stdout);
  };
  hooks.status = [tty](const std::string& line) {
    std::printf(tty ? "\r%s" : "%s\n", line.c_str());
    std::fflush(stdout);
  };
  auto result = run_live(config, hooks);
  if (tty) std::printf("\n");
  if (!result) {
    std::fprintf(stderr, "dartcatch run: %s\n", result.error().message.c_str());
    return 1;
  }
  std::fputs(format_summary(result->summary).c_str(), stdout);
  if (!result->outcomes.empty()) {
    // How near the board got to each tip: the end-to-end accuracy (docs/cameras.md compares cells by it).
    std::vector<double> miss;
    for (const auto& o : result->outcomes) miss.push_back(o.miss_m * 1000.0);
    std::sort(miss.begin(), miss.end());
    std::printf("board miss (tip to board centre at impact, mm): median %.1f, p90 %.1f, max %.1f over %zu throws\n",
                miss[miss.size() / 2], miss[std::min(miss.size() - 1, miss.size() * 9 / 10)], miss.back(), miss.size());
  }
  for (const std::string& line : result->camera_report) std::printf("camera %s\n", line.c_str());
  if (!summary_json.empty()) {
    if (auto w = write_summary_json(summary_json, result->summary); !w) {
      std::fprintf(stderr, "dartcatch run: %s\n", w.error().message.c_str());
      return 1;
    }
  }
  return 0;
}

}  // namespace dartcatch::tools
