#include "dartcatch/tools/latency_report.hpp"

#include <algorithm>
#include <array>
#include <cinttypes>
#include <cmath>
#include <cstdio>

namespace dartcatch::tools {

namespace {

void append(std::string& out, const char* format, auto... args) {
  char buf[600];
  std::snprintf(buf, sizeof buf, format, args...);
  out += buf;
}

// Log axis of the pictures: 1 µs .. 100 ms.
constexpr double kMinUs = 1.0, kMaxUs = 100'000.0;
constexpr int kBinsPerDecade = 8;
constexpr int kBins = 5 * kBinsPerDecade;
double log_fraction(double us) {
  return std::clamp(std::log10(std::max(us, kMinUs) / kMinUs) / std::log10(kMaxUs / kMinUs), 0.0, 1.0);
}

std::string xml_escape(const std::string& s) {
  std::string out;
  for (const char c : s) {
    if (c == '<') out += "&lt;";
    else if (c == '>') out += "&gt;";
    else if (c == '&') out += "&amp;";
    else if (c == '"') out += "&quot;";
    else out += c;
  }
  return out;
}

const char* const kColours[kLatencyStageCount] = {"#7f7f7f", "#8c564b", "#1f77b4", "#2ca02c", "#9467bd",
                                                  "#d62728", "#ff7f0e", "#17becf", "#bcbd22"};

std::uint64_t trigger_of(const TriggerRow& r) { return r.stages.t_ns[static_cast<int>(shm::Stage::trigger)]; }

void over_time_panel(std::string& out, const std::vector<TriggerRow>& rows, const LatencyView& view, int x0, int y0,
                     int w, int h) {
  append(out, "<rect x=\"%d\" y=\"%d\" width=\"%d\" height=\"%d\" fill=\"#fcfcfa\" stroke=\"#999\"/>\n", x0, y0, w, h);
  const bool can = can_stages_present(view.snapshot);
  append(out, "<text x=\"%d\" y=\"%d\" font-size=\"13\">latency over time (log scale): frame complete -&gt; setpoint sent (red), "
              "trigger -&gt; setpoint sent (orange), detection (blue)%s; dashed: budget %.0f us</text>\n",
         x0, y0 - 6, can ? ", trigger -&gt; CAN TX (olive)" : "", view.budget_us);
  const std::int64_t t0 = rows.empty() ? 0 : static_cast<std::int64_t>(trigger_of(rows.front()));
  const std::int64_t t1 = rows.empty() ? 1 : std::max<std::int64_t>(static_cast<std::int64_t>(trigger_of(rows.back())), t0 + 1);
  const auto sx = [&](std::int64_t t) { return x0 + w * static_cast<double>(t - t0) / static_cast<double>(t1 - t0); };
  const auto sy = [&](double us) { return y0 + h - h * log_fraction(us); };
  for (double us = kMinUs; us <= kMaxUs; us *= 10) {
    append(out, "<line x1=\"%d\" y1=\"%.1f\" x2=\"%d\" y2=\"%.1f\" stroke=\"#ddd\"/>\n", x0, sy(us), x0 + w, sy(us));
    append(out, "<text x=\"%d\" y=\"%.1f\" font-size=\"10\" text-anchor=\"end\">%s</text>\n", x0 - 4, sy(us) + 3,
           us >= 1000 ? (std::to_string(static_cast<int>(us / 1000)) + " ms").c_str() : (std::to_string(static_cast<int>(us)) + " us").c_str());
  }
  const double seconds = 1e-9 * static_cast<double>(t1 - t0);
  const double step = seconds > 60 ? 10 : seconds > 10 ? 5 : 1;
  for (double s = 0; s <= seconds; s += step) {
    const double x = sx(t0 + static_cast<std::int64_t>(s * 1e9));
    append(out, "<text x=\"%.1f\" y=\"%d\" font-size=\"10\" text-anchor=\"middle\">%.0f s</text>\n", x, y0 + h + 12, s);
  }
  append(out, "<line x1=\"%d\" y1=\"%.1f\" x2=\"%d\" y2=\"%.1f\" stroke=\"#d62728\" stroke-dasharray=\"5,4\"/>\n", x0,
         sy(view.budget_us), x0 + w, sy(view.budget_us));
  for (const std::size_t k : {std::size_t{2}, std::size_t{6}, kBudgetStage, kFirstCanStage + 1}) {
    if (is_can_stage(k) && !can) continue;
    append(out, "<g fill=\"%s\" fill-opacity=\"0.6\">\n", kColours[k]);
    for (const TriggerRow& r : rows) {
      const std::int64_t ns = stage_interval_ns(r, latency_stages()[k]);
      if (ns < 0) continue;
      append(out, "<circle cx=\"%.1f\" cy=\"%.1f\" r=\"1.3\"/>\n", sx(static_cast<std::int64_t>(trigger_of(r))), sy(1e-3 * static_cast<double>(ns)));
    }
    out += "</g>\n";
  }
}

void histogram_panel(std::string& out, const std::vector<TriggerRow>& rows, std::size_t k, const Percentiles& p,
                     int x0, int y0, int w, int h) {
  std::array<std::uint64_t, kBins> bins{};
  for (const TriggerRow& r : rows) {
    const std::int64_t ns = stage_interval_ns(r, latency_stages()[k]);
    if (ns < 0) continue;
    const auto b = static_cast<std::size_t>(std::min<double>(kBins - 1, std::floor(kBins * log_fraction(1e-3 * static_cast<double>(ns)))));
    ++bins[b];
  }
  const std::uint64_t most = std::max<std::uint64_t>(1, *std::max_element(bins.begin(), bins.end()));
  append(out, "<rect x=\"%d\" y=\"%d\" width=\"%d\" height=\"%d\" fill=\"#fcfcfa\" stroke=\"#999\"/>\n", x0, y0, w, h);
  append(out, "<text x=\"%d\" y=\"%d\" font-size=\"12\">%s</text>\n", x0, y0 - 20, xml_escape(latency_stages()[k].label).c_str());
  append(out, "<text x=\"%d\" y=\"%d\" font-size=\"10\">n %" PRIu64 ", p50 %.1f, p99 %.1f, p99.9 %.1f, max %.1f us</text>\n", x0,
         y0 - 6, p.count, p.p50_us, p.p99_us, p.p999_us, p.max_us);
  const double bw = static_cast<double>(w) / kBins;
  for (int b = 0; b < kBins; ++b) {
    if (bins[static_cast<std::size_t>(b)] == 0) continue;
    // Square-root height: the rare slow bins stay visible next to the median's.
    const double bh = (h - 4) * std::sqrt(static_cast<double>(bins[static_cast<std::size_t>(b)]) / static_cast<double>(most));
    append(out, "<rect x=\"%.1f\" y=\"%.1f\" width=\"%.1f\" height=\"%.1f\" fill=\"%s\"/>\n", x0 + b * bw, y0 + h - bh, bw - 1, bh,
           kColours[k]);
  }
  for (int d = 0; d <= 5; ++d) {
    static const char* const labels[] = {"1us", "10us", "100us", "1ms", "10ms", "100ms"};
    append(out, "<text x=\"%.1f\" y=\"%d\" font-size=\"9\" text-anchor=\"middle\">%s</text>\n", x0 + d * kBinsPerDecade * bw, y0 + h + 11,
           labels[d]);
  }
}

}  // namespace

std::string latency_report_svg(const std::vector<TriggerRow>& rows, const LatencyView& view) {
  constexpr int kWidth = 1200, kHist = 260, kHistH = 110, kColumns = 4;
  const std::size_t stages = can_stages_present(view.snapshot) ? kLatencyStageCount : kFirstCanStage;
  const int rows_of_hist = (static_cast<int>(stages) + kColumns - 1) / kColumns;
  const int height = 60 + 300 + 50 + rows_of_hist * (kHistH + 60) + 20;
  std::string out;
  append(out, "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%d\" height=\"%d\" font-family=\"sans-serif\">\n", kWidth, height);
  append(out, "<rect width=\"%d\" height=\"%d\" fill=\"white\"/>\n", kWidth, height);
  const LatencyCounts& c = view.snapshot.counts;
  append(out, "<text x=\"20\" y=\"24\" font-size=\"16\">dartcatch latency: %s, %" PRIu64 " triggers, %" PRIu64 " setpoints, %" PRIu64
              " partial, %" PRIu64 " telemetry records lost, %" PRIu64 " deadline misses (&gt; %.0f us)</text>\n",
         xml_escape(view.source).c_str(), c.triggers, c.setpoints, c.triggers_partial, c.telemetry_lost, c.deadline_misses, view.budget_us);
  over_time_panel(out, rows, view, 70, 60, kWidth - 100, 300);
  for (std::size_t k = 0; k < stages; ++k) {
    const int col = static_cast<int>(k) % kColumns, row = static_cast<int>(k) / kColumns;
    histogram_panel(out, rows, k, view.snapshot.since_start[k], 30 + col * (kHist + 30), 60 + 300 + 70 + row * (kHistH + 60), kHist,
                    kHistH);
  }
  out += "</svg>\n";
  return out;
}

// The thread that runs each stage (docs/pipeline.md "Threads"): one track per stage and thread.
namespace {
struct TraceTrack {
  int tid;
  std::size_t stage;  // in latency_stages()
  const char* name;
};
constexpr std::size_t kStageTracks = 6;  // five along the path, then the CAN sink's
constexpr TraceTrack kTracks[kStageTracks] = {
    {1, 0, "camera (dc-sensor): trigger -> exposure start"},
    {2, 1, "camera (dc-sensor): exposure + readout -> frame complete"},
    {3, 2, "detector workers (dc-detect): frame complete -> detection"},
    {4, 3, "tracker (dc-tracker): detection -> track update"},
    {5, 4, "tracker (dc-tracker): track update -> setpoint sent"},
    {6, kFirstCanStage, "CAN sink (offer, kernel; stamp read by dc-can): setpoint handed -> CAN TX stamp"},
};
constexpr int kDeadlineTid = 5;     // deadline misses: instants on the setpoint track
constexpr int kDeadlineTrack = -1;  // Event::track of a deadline miss
}  // namespace

std::string latency_trace_json(const std::vector<TriggerRow>& rows, const LatencyView& view) {
  const int pid = view.pid > 0 ? view.pid : 1;
  const std::size_t tracks = can_stages_present(view.snapshot) ? kStageTracks : kStageTracks - 1;
  const std::uint64_t t0 = rows.empty() ? 0 : trigger_of(rows.front());
  std::string out = "{\"displayTimeUnit\": \"ns\", \"otherData\": {\"source\": \"dartcatch latency\"}, \"traceEvents\": [\n";
  append(out, "{\"ph\": \"M\", \"name\": \"process_name\", \"pid\": %d, \"tid\": 0, \"ts\": 0, \"args\": {\"name\": %s}}",
         pid, json_quote("dartcatch appliance (" + view.source + ")").c_str());
  for (std::size_t k = 0; k < tracks; ++k) {
    const TraceTrack& t = kTracks[k];
    append(out, ",\n{\"ph\": \"M\", \"name\": \"thread_name\", \"pid\": %d, \"tid\": %d, \"ts\": 0, \"args\": {\"name\": \"%s\"}}", pid, t.tid, t.name);
    append(out, ",\n{\"ph\": \"M\", \"name\": \"thread_sort_index\", \"pid\": %d, \"tid\": %d, \"ts\": 0, \"args\": {\"sort_index\": %d}}", pid, t.tid,
           t.tid);
  }
  // Slices in time order. Per trigger the stages follow each other; when a stall makes a stage's
  // slice begin before the previous trigger's slice on that track ended, it goes on a second lane
  // of the track (tid + 10, ...), so every lane holds slices that do not overlap (what trace
  // viewers require of one thread).
  struct Event {
    std::uint64_t ts_ns, dur_ns;
    int track;  // index into kTracks, or kDeadlineTrack
    std::uint64_t seq;
    double miss_us;
  };
  std::vector<Event> events;
  events.reserve(rows.size() * tracks);
  for (const TriggerRow& r : rows) {
    for (std::size_t k = 0; k < tracks; ++k) {
      const LatencyStageSpec& spec = latency_stages()[kTracks[k].stage];
      const std::int64_t ns = stage_interval_ns(r, spec);
      if (ns < 0 || point_ns(r, spec.from) < t0) continue;
      events.push_back({point_ns(r, spec.from) - t0, static_cast<std::uint64_t>(ns), static_cast<int>(k), r.stages.frame_sequence, 0.0});
    }
    const std::int64_t ns = stage_interval_ns(r, latency_stages()[kBudgetStage]);
    if (ns >= 0 && 1e-3 * static_cast<double>(ns) > view.budget_us) {
      events.push_back({point_ns(r, StagePoint::setpoint_sent) - t0, 0, kDeadlineTrack, r.stages.frame_sequence, 1e-3 * static_cast<double>(ns)});
    }
  }
  std::stable_sort(events.begin(), events.end(), [](const Event& a, const Event& b) { return a.ts_ns < b.ts_ns; });
  std::array<std::vector<std::uint64_t>, kStageTracks> lane_end;  // per track, per lane: where its last slice ended
  std::vector<std::pair<int, int>> extra_lanes;                   // (tid, track) named after the loop
  std::string body;
  for (const Event& e : events) {
    if (e.track == kDeadlineTrack) {
      append(body, ",\n{\"ph\": \"i\", \"s\": \"t\", \"name\": \"deadline miss\", \"cat\": \"deadline\", \"pid\": %d, \"tid\": %d, \"ts\": %.3f, "
                   "\"args\": {\"trigger\": %" PRIu64 ", \"frame_complete_to_setpoint_us\": %.3f}}",
             pid, kDeadlineTid, 1e-3 * static_cast<double>(e.ts_ns), e.seq, e.miss_us);
      continue;
    }
    const TraceTrack& track = kTracks[e.track];
    auto& lanes = lane_end[static_cast<std::size_t>(e.track)];
    std::size_t lane = 0;
    while (lane < lanes.size() && lanes[lane] > e.ts_ns) ++lane;
    if (lane == lanes.size()) {
      lanes.push_back(0);
      if (lane > 0) extra_lanes.emplace_back(track.tid + 10 * static_cast<int>(lane), e.track);
    }
    lanes[lane] = e.ts_ns + e.dur_ns;
    append(body, ",\n{\"ph\": \"X\", \"name\": \"%s\", \"cat\": \"stage\", \"pid\": %d, \"tid\": %d, \"ts\": %.3f, \"dur\": %.3f, \"args\": {\"trigger\": %" PRIu64 "}}",
           latency_stages()[track.stage].label, pid, track.tid + 10 * static_cast<int>(lane), 1e-3 * static_cast<double>(e.ts_ns),
           1e-3 * static_cast<double>(e.dur_ns), e.seq);
  }
  for (const auto& [tid, track] : extra_lanes) {
    append(out, ",\n{\"ph\": \"M\", \"name\": \"thread_name\", \"pid\": %d, \"tid\": %d, \"ts\": 0, \"args\": {\"name\": \"%s (overlapping, lane %d)\"}}",
           pid, tid, kTracks[track].name, tid / 10 + 1);
  }
  out += body;
  out += "\n]}\n";
  return out;
}

Result<LatencyReportFiles> write_latency_report(const std::filesystem::path& folder, const std::vector<TriggerRow>& rows,
                                                const LatencyView& view) {
  std::error_code ec;
  std::filesystem::create_directories(folder, ec);
  if (ec) return fail(folder.string() + ": cannot create the report folder: " + ec.message());
  LatencyReportFiles files{folder / "latency.svg", folder / "latency-trace.json"};
  if (auto w = write_text_atomically(files.svg, latency_report_svg(rows, view)); !w) return std::unexpected(w.error());
  if (auto w = write_text_atomically(files.trace, latency_trace_json(rows, view)); !w) return std::unexpected(w.error());
  return files;
}

}  // namespace dartcatch::tools
