// dartcatch trigger: list the trigger sources, run one (configure + start, pulse, show its events
// and clock-sync quality live, stop), or stop a USB controller left running (docs/trigger.md).
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cinttypes>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include "cli_args.hpp"
#include "dartcatch/drivers/trigger/trigger_source.hpp"
#include "dartcatch/tools/commands.hpp"
#include "trigger_sources.hpp"

namespace dartcatch::tools {

namespace {

std::atomic<bool> g_trigger_stop{false};
void on_signal(int) { g_trigger_stop.store(true); }

std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

void source_options(ArgParser& parser, TriggerSourceOptions& o) {
  parser.option("source", &o.source, "sim | gpio | usb (default sim)");
  parser.option("chip", &o.chip, "gpio: the chip (gpiochip0, /dev/gpiochip0 or its label)");
  parser.option("output-line", &o.output_line, "gpio: the output line that pulses the cameras (name or offset)");
  parser.option("input-line", &o.input_line, "gpio: an input wired to the output, for the kernel's edge timestamps");
  parser.option("priority", &o.priority, "gpio: SCHED_FIFO priority of the pulse thread (default 0)");
  parser.option("vid-pid", &o.vid_pid, "usb: VID:PID in hex (default 1209:0001)");
  parser.option("serial", &o.serial, "usb: the controller's serial number (default: the only one)");
  parser.option("ping-rate", &o.ping_rate_hz, "usb: clock-sync exchanges per second (default 10)");
}

// Inter-event intervals, for the end-of-run summary.
struct IntervalStats {
  std::uint64_t n = 0;
  double sum = 0, sum_sq = 0, min = 1e300, max = 0;
  void add(double v) {
    ++n;
    sum += v;
    sum_sq += v * v;
    min = std::min(min, v);
    max = std::max(max, v);
  }
  double mean() const { return n ? sum / static_cast<double>(n) : 0.0; }
  double sigma() const { return n > 1 ? std::sqrt(std::max(sum_sq / static_cast<double>(n) - mean() * mean(), 0.0)) : 0.0; }
};

std::string sync_text(const trigger::TriggerStatus& s) {
  if (!s.clock_sync) return "";
  const trigger::ClockSyncStatus& c = *s.clock_sync;
  char line[240];
  std::snprintf(line, sizeof line, " | clock sync %s: offset %.0f ns, drift %.3f ppm, residual %.0f ns (%u pings, %u outliers, rtt %.0f us)",
                c.converged ? "converged" : "not converged", c.offset_ns, c.drift_ppm, c.residual_ns, c.pings, c.outliers,
                static_cast<double>(c.last_ping_round_trip_ns) / 1e3);
  return line;
}

std::string status_text(const trigger::TriggerStatus& s) {
  char line[300];
  std::snprintf(line, sizeof line, "%s | events %" PRIu64 " | gaps %" PRIu64 " | overflow %" PRIu64 " | late %" PRIu64
                " | disconnects %" PRIu64 " reconnects %" PRIu64 "%s%s",
                trigger::to_string(s.state), s.counters.events, s.counters.sequence_gaps, s.counters.overflow_dropped,
                s.counters.late_pulses, s.counters.disconnects, s.counters.reconnects,
                *s.last_error != '\0' ? " | last error: " : "", s.last_error);
  return line + sync_text(s);
}

int monitor(Args args) {
  TriggerSourceOptions o;
  double rate = 100.0, width_us = 100.0, duration = 0.0;
  std::uint64_t count = 0;
  bool events = false;
  std::string log_file;
  ArgParser parser("dartcatch trigger monitor",
                   "Configures and starts a trigger source, shows its events and clock-sync quality live (once a\n"
                   "second), stops it at the end (--duration, --count, or SIGINT/SIGTERM) and prints a summary.");
  source_options(parser, o);
  parser.option("rate", &rate, "pulses per second (default 100)");
  parser.option("width-us", &width_us, "pulse width, us (default 100)");
  parser.option("count", &count, "pulses to make, then stop (default 0: until stopped)");
  parser.option("duration", &duration, "seconds to run (default 0: until --count or SIGINT/SIGTERM)");
  parser.flag("events", &events, "print every event");
  parser.option("log", &log_file, "write the events to this trigger log (CSV, docs/trigger.md \"Trigger log\")");
  if (const int code = parse_or_exit_code(parser, args); code >= 0) return code;

  trigger::TriggerSettings settings;
  settings.rate_hz = rate;
  settings.pulse_width_ns = std::llround(width_us * 1e3);
  settings.count = count;
  if (auto valid = trigger::validate(settings); !valid) {
    std::fprintf(stderr, "dartcatch trigger monitor: %s\n", valid.error().message.c_str());
    return 2;
  }
  auto opened = open_trigger_source(o);
  if (!opened) {
    std::fprintf(stderr, "dartcatch trigger monitor: %s\n", opened.error().message.c_str());
    return 1;
  }
  trigger::TriggerSource& source = **opened;
  std::FILE* log = nullptr;
  if (!log_file.empty()) {
    log = std::fopen(log_file.c_str(), "w");
    if (log == nullptr) {
      std::fprintf(stderr, "dartcatch trigger monitor: %s: cannot write the trigger log\n", log_file.c_str());
      return 1;
    }
    std::fprintf(log, "seq,host_ns,uncertainty_ns,device_ns,source,quality\n");
  }
  struct sigaction action{};
  action.sa_handler = on_signal;
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);

  if (auto started = source.start(settings); !started) {
    std::fprintf(stderr, "dartcatch trigger monitor: %s: %s\n", source.name().c_str(), started.error().message.c_str());
    if (log != nullptr) std::fclose(log);
    return 1;
  }
  for (const std::string& w : take_trigger_warnings(source)) std::fprintf(stderr, "warning: %s\n", w.c_str());
  std::printf("dartcatch trigger monitor: %s at %.3f Hz, pulse %.1f us%s\n", source.name().c_str(), rate, width_us,
              count ? (", " + std::to_string(count) + " pulses").c_str() : "");
  std::fflush(stdout);

  const std::int64_t t0 = now_ns();
  const std::int64_t end = duration > 0 ? t0 + std::llround(duration * 1e9) : INT64_MAX;
  std::int64_t next_status = t0 + 1'000'000'000;
  std::uint64_t received = 0, out_of_order = 0, since_status = 0;
  std::int64_t last_seq = -1, last_host = 0;
  IntervalStats intervals;
  trigger::TimestampQuality quality = trigger::TimestampQuality::scheduled;
  while (!g_trigger_stop.load()) {
    trigger::TriggerEvent e;
    bool any = false;
    while (source.poll_event(e)) {
      any = true;
      ++received;
      ++since_status;
      quality = e.quality;
      if (last_seq >= 0) {
        if (e.sequence <= last_seq || e.host_ns <= last_host) ++out_of_order;
        else intervals.add(static_cast<double>(e.host_ns - last_host) / static_cast<double>(e.sequence - last_seq));
      }
      if (events) {
        std::printf("event %" PRId64 " host %" PRId64 " ns dt %.1f us +-%.1f us device %" PRId64 " %s\n", e.sequence, e.host_ns,
                    last_seq >= 0 ? static_cast<double>(e.host_ns - last_host) / 1e3 : 0.0,
                    static_cast<double>(e.uncertainty_ns) / 1e3, e.device_ns, trigger::to_string(e.quality));
      }
      if (log != nullptr) {
        std::fprintf(log, "%" PRId64 ",%" PRId64 ",%" PRId64 ",%" PRId64 ",%s,%s\n", e.sequence, e.host_ns, e.uncertainty_ns,
                     e.device_ns, trigger::to_string(e.source), trigger::to_string(e.quality));
      }
      last_seq = e.sequence;
      last_host = e.host_ns;
    }
    const std::int64_t now = now_ns();
    const trigger::TriggerStatus st = source.status();
    if (now >= next_status) {
      std::printf("t %6.1f s | %" PRIu64 " events/s | last seq %" PRId64 " | %s | %s\n", 1e-9 * static_cast<double>(now - t0),
                  since_status, last_seq, trigger::to_string(quality), status_text(st).c_str());
      std::fflush(stdout);
      since_status = 0;
      next_status += 1'000'000'000;
    }
    if (now >= end) break;
    if (count != 0 && received >= count) break;
    if (st.state == trigger::TriggerState::failed || (count != 0 && st.state == trigger::TriggerState::stopped && !any)) break;
    std::this_thread::sleep_for(std::chrono::microseconds(500));
  }
  source.stop();
  trigger::TriggerEvent e;
  while (source.poll_event(e)) ++received;  // what came in while stopping: counted, not shown
  if (log != nullptr) std::fclose(log);
  const trigger::TriggerStatus st = source.status();
  const double seconds = 1e-9 * static_cast<double>(now_ns() - t0);
  std::printf("trigger %s: %" PRIu64 " events in %.1f s; period %.1f us mean, %.2f us sigma, %.1f..%.1f us; %" PRIu64
              " out of order\n%s\n",
              source.name().c_str(), received, seconds, intervals.mean() / 1e3, intervals.sigma() / 1e3,
              intervals.n ? intervals.min / 1e3 : 0.0, intervals.max / 1e3, out_of_order, status_text(st).c_str());
  return st.state == trigger::TriggerState::failed ? 1 : 0;
}

int list(Args args) {
  TriggerSourceOptions o;
  ArgParser parser("dartcatch trigger list", "Lists the trigger sources found: the simulated line, GPIO chips and lines, USB trigger controllers.");
  source_options(parser, o);
  if (const int code = parse_or_exit_code(parser, args); code >= 0) return code;
  auto lines = list_trigger_sources(o);
  if (!lines) {
    std::fprintf(stderr, "dartcatch trigger list: %s\n", lines.error().message.c_str());
    return 1;
  }
  for (const std::string& l : *lines) std::printf("%s\n", l.c_str());
  return 0;
}

constexpr const char* kUsage =
    "usage: dartcatch trigger SUBCOMMAND [options]   (--help for each)\n"
    "\n"
    "The cell's trigger sources (docs/trigger.md).\n"
    "\n"
    "subcommands:\n"
    "  list      the sources found: the simulated line, GPIO chips and their lines, USB trigger controllers\n"
    "  monitor   configure and start a source, show its events and clock-sync quality live, stop it\n";

}  // namespace

int run_trigger(Args args) {
  if (args.empty() || args[0] == "--help" || args[0] == "-h") {
    std::fputs(kUsage, args.empty() ? stderr : stdout);
    return args.empty() ? 2 : 0;
  }
  const std::string_view sub = args[0];
  const Args rest = args.subspan(1);
  if (sub == "list") return list(rest);
  if (sub == "monitor") return monitor(rest);
  std::fprintf(stderr, "dartcatch trigger: unknown subcommand '%.*s'\n\n%s", static_cast<int>(sub.size()), sub.data(), kUsage);
  return 2;
}

}  // namespace dartcatch::tools
