// dartcatch latency: the latency profiler. Observes a running appliance's shared memory
// read-only (shm::Observer: no reader id, no frames, no writes, no locks) and shows the
// per-stage latency of every processed trigger from the tracker's telemetry ring (and, with
// setpoints on CAN, the CAN sink's transmit stamps), the deadline misses and the cameras' drops,
// refreshed in place; --json/--csv for scripts (docs/latency.md).
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <optional>
#include <thread>

#include "appliance_observer.hpp"
#include "cli_args.hpp"
#include "dartcatch/tools/commands.hpp"
#include "dartcatch/tools/latency_join.hpp"
#include "dartcatch/tools/latency_output.hpp"
#include "dartcatch/tools/latency_profile.hpp"
#include "dartcatch/tools/latency_report.hpp"

namespace dartcatch::tools {

namespace {

std::atomic<bool> g_latency_stop{false};
void on_latency_signal(int) { g_latency_stop.store(true); }

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

struct Options {
  std::string prefix = "/dartcatch", json, csv, report, from_csv;
  double window_s = 10.0, budget_us = 1000.0, interval_s = 0.5, duration_s = 0.0, wait_s = 0.0;
  bool quiet = false;
};

// Where the output goes: the terminal (in place), or lines when stdout is not a terminal.
class Display {
 public:
  explicit Display(bool quiet) : quiet_(quiet), tty_(isatty(STDOUT_FILENO) != 0) {}
  void show(const LatencyView& v) {
    if (quiet_) return;
    if (tty_) {
      std::printf("\x1b[H\x1b[J%s", format_latency_terminal(v).c_str());  // home, clear: redraw in place
    } else {
      std::printf("%s\n", format_latency_line(v).c_str());
    }
    std::fflush(stdout);
  }
  void final(const LatencyView& v) {
    if (quiet_) return;
    if (tty_) std::printf("\x1b[H\x1b[J");
    std::printf("%s", format_latency_terminal(v).c_str());
    std::fflush(stdout);
  }

 private:
  bool quiet_, tty_;
};

int finish(const Options& o, const LatencyView& view, const std::vector<TriggerRow>& rows) {
  if (!o.json.empty()) {
    if (auto w = write_text_atomically(o.json, format_latency_json(view)); !w) {
      std::fprintf(stderr, "dartcatch latency: %s\n", w.error().message.c_str());
      return 1;
    }
  }
  if (!o.report.empty()) {
    auto r = write_latency_report(o.report, rows, view);
    if (!r) {
      std::fprintf(stderr, "dartcatch latency: %s\n", r.error().message.c_str());
      return 1;
    }
    std::printf("report: %s, %s\n", r->svg.c_str(), r->trace.c_str());
  }
  return 0;
}

int offline(const Options& o) {
  auto rows = read_stage_csv(o.from_csv);
  if (!rows) {
    std::fprintf(stderr, "dartcatch latency: %s\n", rows.error().message.c_str());
    return 2;
  }
  int cameras = 1;
  for (const auto& r : *rows) cameras = std::max(cameras, 32 - __builtin_clz(r.stages.cameras_present | 1u));
  LatencyProfile profile(o.window_s, o.budget_us, cameras);
  for (const auto& r : *rows) {
    profile.add(r.stages);
    if (r.can_tx_ns != 0) {
      shm::CanTxStamp can;
      can.trigger_sequence = r.stages.frame_sequence;
      can.trigger_ns = r.stages.t_ns[static_cast<int>(shm::Stage::trigger)];
      can.handed_ns = r.setpoint_handed_ns;
      can.tx_ns = r.can_tx_ns;
      profile.add_can_tx(can);
    }
  }
  LatencyView view{o.from_csv, 0, 0.0, o.window_s, o.budget_us, true, {}, profile.snapshot()};
  Display(o.quiet).final(view);
  return finish(o, view, *rows);
}

}  // namespace

int run_latency(Args args) {
  Options o;
  ArgParser parser("dartcatch latency",
                   "The latency profiler: attaches read-only to a running appliance's shared memory and shows\n"
                   "per-stage latency (trigger -> exposure -> frame complete -> detection -> track update ->\n"
                   "setpoint sent -> CAN TX with setpoints: can), deadline misses and drops, live; ends when the\n"
                   "appliance stops (docs/latency.md).");
  parser.option("prefix", &o.prefix, "the appliance's shm.prefix: segments <prefix>-cam<N>");
  parser.option("window", &o.window_s, "sliding window, seconds of trigger time");
  parser.option("budget-us", &o.budget_us, "deadline for frame complete -> setpoint sent, us");
  parser.option("interval", &o.interval_s, "refresh period of the view and --json, seconds");
  parser.option("duration", &o.duration_s, "stop after this many seconds (0: when the appliance stops, or SIGINT)");
  parser.option("wait", &o.wait_s, "wait this many seconds for an appliance to appear (0: do not wait)");
  parser.option("json", &o.json, "write the figures as JSON to this file, at every refresh and at the end");
  parser.option("csv", &o.csv, "write every processed trigger's stage times to this CSV file");
  parser.option("report", &o.report, "at the end, write latency.svg and latency-trace.json into this folder");
  parser.option("from-csv", &o.from_csv, "no appliance: read a --csv file written before and show/report it");
  parser.flag("quiet", &o.quiet, "no view on stdout (for scripts using --json/--csv)");
  if (const int code = parse_or_exit_code(parser, args); code >= 0) return code;
  if (o.window_s <= 0 || o.interval_s <= 0 || o.budget_us <= 0 || o.duration_s < 0 || o.wait_s < 0) {
    std::fprintf(stderr, "dartcatch latency: --window, --interval and --budget-us must be > 0, --duration and --wait >= 0\n");
    return 2;
  }
  if (!o.from_csv.empty()) return offline(o);

  struct sigaction action {};
  action.sa_handler = on_latency_signal;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);

  const auto started = std::chrono::steady_clock::now();
  std::optional<ApplianceObserver> appliance;
  for (;;) {
    auto found = ApplianceObserver::find(o.prefix);
    if (found) {
      appliance.emplace(std::move(*found));
      break;
    }
    if (found.error().kind != FindFailure::no_appliance || seconds_since(started) >= o.wait_s || g_latency_stop.load()) {
      std::fprintf(stderr, "dartcatch latency: %s\n", found.error().message.c_str());
      return 3;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }

  std::ofstream csv;
  if (!o.csv.empty()) {
    csv.open(o.csv, std::ios::trunc);
    if (!csv) {
      std::fprintf(stderr, "dartcatch latency: %s: cannot write\n", o.csv.c_str());
      return 1;
    }
    csv << kStageCsvHeader << '\n';
  }
  LatencyProfile profile(o.window_s, o.budget_us, appliance->cameras());
  CanTxJoin join;
  std::vector<TriggerRow> rows;  // for the report
  shm::TelemetryRing::Cursor cursor;
  shm::CanTxRing::Cursor can_cursor;
  std::uint64_t lost_seen = 0, can_lost_seen = 0;
  Display display(o.quiet);
  const auto take_rows = [&] {
    while (const auto row = join.next()) {
      if (csv.is_open()) csv << stage_csv_row(*row) << '\n';
      if (!o.report.empty()) rows.push_back(*row);
    }
  };
  const auto drain = [&] {
    // The counts first: every record they count is in the ring by the time it is read below.
    const shm::CanTxCounters& can = appliance->can_tx_counters();
    const bool can_active = can.active.load(std::memory_order_acquire) != 0;
    profile.set_can_counts(can_active, can.setpoints_sent.load(std::memory_order_relaxed), can.stamped.load(std::memory_order_relaxed),
                           can.unmatched.load(std::memory_order_relaxed));
    join.set_can_active(can_active);
    while (const auto r = appliance->telemetry().read(cursor)) {
      profile.add(*r);
      join.add(*r);
    }
    while (const auto r = appliance->can_tx().read(can_cursor)) {
      profile.add_can_tx(*r);
      join.add(*r);
    }
    profile.add_lost(cursor.lost - lost_seen);
    lost_seen = cursor.lost;
    profile.add_can_tx_lost(can_cursor.lost - can_lost_seen);
    can_lost_seen = can_cursor.lost;
    take_rows();
  };
  const auto view_now = [&](bool stopped) {
    return LatencyView{o.prefix, appliance->pid(), seconds_since(started), o.window_s, o.budget_us, stopped,
                       appliance->health(), profile.snapshot()};
  };

  bool stopped = false;
  double next_refresh = 0.0;
  for (;;) {
    // Alive first, then drain: what the tracker wrote before it stopped is all read.
    const bool alive = appliance->alive();
    if (appliance->find_more_cameras()) profile.set_cameras(appliance->cameras());
    drain();
    if (!alive) {
      stopped = true;
      break;
    }
    const double t = seconds_since(started);
    if (g_latency_stop.load() || (o.duration_s > 0 && t >= o.duration_s)) break;
    if (t >= next_refresh) {
      next_refresh = t + o.interval_s;
      const LatencyView v = view_now(false);
      display.show(v);
      if (!o.json.empty()) (void)write_text_atomically(o.json, format_latency_json(v));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  join.finish();
  take_rows();
  if (csv.is_open()) csv.flush();
  const LatencyView v = view_now(stopped);
  display.final(v);
  return finish(o, v, rows);
}

}  // namespace dartcatch::tools
