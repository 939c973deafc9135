#include "dartcatch/tools/latency_output.hpp"

#include <charconv>
#include <cinttypes>
#include <cstdio>
#include <fstream>
#include <unistd.h>

namespace dartcatch::tools {

namespace {

std::string percentiles_cells(const Percentiles& p) {
  char cell[120];
  std::snprintf(cell, sizeof cell, "%7" PRIu64 " %8.1f %8.1f %8.1f %8.1f %9.1f", p.count, p.p50_us, p.p90_us, p.p99_us,
                p.p999_us, p.max_us);
  return cell;
}

std::string percentiles_json(const Percentiles& p) {
  char text[240];
  std::snprintf(text, sizeof text,
                "{\"count\": %" PRIu64 ", \"p50_us\": %.3f, \"p90_us\": %.3f, \"p99_us\": %.3f, \"p999_us\": %.3f, \"max_us\": %.3f}",
                p.count, p.p50_us, p.p90_us, p.p99_us, p.p999_us, p.max_us);
  return text;
}

}  // namespace

std::string json_quote(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (static_cast<unsigned char>(c) < 0x20) {
      char esc[8];
      std::snprintf(esc, sizeof esc, "\\u%04x", c);
      out += esc;
      continue;
    }
    out += c;
  }
  return out + "\"";
}

namespace {

std::string histogram_text(const LatencySnapshot& s) {
  std::uint64_t most = 0;
  for (const auto n : s.window_histogram) most = std::max(most, n);
  std::string out;
  for (std::size_t b = 0; b < s.window_histogram.size(); ++b) {
    char label[32];
    if (b == 0) {
      std::snprintf(label, sizeof label, "      < %5.0f", kHistogramEdgesUs[0]);
    } else if (b == s.window_histogram.size() - 1) {
      std::snprintf(label, sizeof label, "     >= %5.0f", kHistogramEdgesUs[b - 1]);
    } else {
      std::snprintf(label, sizeof label, "%5.0f - %5.0f", kHistogramEdgesUs[b - 1], kHistogramEdgesUs[b]);
    }
    const auto bar = most == 0 ? 0 : static_cast<int>((50 * s.window_histogram[b] + most - 1) / most);
    char line[120];
    std::snprintf(line, sizeof line, "  %s us %7" PRIu64 " %s\n", label, s.window_histogram[b], std::string(static_cast<std::size_t>(bar), '#').c_str());
    out += line;
  }
  return out;
}

}  // namespace

std::string format_latency_terminal(const LatencyView& v) {
  const LatencySnapshot& s = v.snapshot;
  const LatencyCounts& c = s.counts;
  std::string out;
  char line[400];
  std::snprintf(line, sizeof line, "dartcatch latency: %s%s%s, %.1f s%s\n", v.source.c_str(),
                v.pid > 0 ? (" (appliance pid " + std::to_string(v.pid) + ")").c_str() : "",
                v.cameras.empty() ? "" : (", " + std::to_string(v.cameras.size()) + " cameras").c_str(), v.elapsed_s,
                v.stopped ? " -- appliance stopped, final figures" : "");
  out += line;
  std::snprintf(line, sizeof line,
                "triggers %" PRIu64 " (%" PRIu64 " partial, %" PRIu64 " ROI, %" PRIu64 " with an incomplete frame) | frames %" PRIu64
                " | setpoints %" PRIu64 " | telemetry lost %" PRIu64 "\n",
                c.triggers, c.triggers_partial, c.triggers_windowed, c.triggers_unusable, c.frames, c.setpoints, c.telemetry_lost);
  out += line;
  std::snprintf(line, sizeof line,
                "deadline %.0f us (frame complete -> setpoint sent): %" PRIu64 " missed in the window, %" PRIu64 " since start\n",
                v.budget_us, c.deadline_misses_window, c.deadline_misses);
  out += line;
  for (const CameraHealth& k : v.cameras) {
    std::snprintf(line, sizeof line,
                  "%s: frames %" PRIu64 ", incomplete %" PRIu64 ", dropped: %" PRIu64 " no buffer, %" PRIu64 " by the camera, %" PRIu64
                  " reader ring full | published %" PRIu64 ", loans refused (pool empty) %" PRIu64 "\n",
                  k.segment.c_str(), k.frames, k.incomplete, k.underruns, k.sensor_drops, k.ring_full_drops, k.published, k.pool_exhausted_drops);
    out += line;
  }
  const bool can = can_stages_present(s);
  if (can && c.can_active) {
    std::snprintf(line, sizeof line,
                  "CAN TX: %" PRIu64 " setpoint frames sent, %" PRIu64 " stamped, %" PRIu64 " without a stamp, %" PRIu64
                  " stamps unmatched | records read %" PRIu64 ", lost %" PRIu64 "\n",
                  c.can_sent, c.can_stamped, can_without_stamp(c), c.can_unmatched, c.can_tx, c.can_tx_lost);
    out += line;
  }
  char window[40];
  std::snprintf(window, sizeof window, "last %.0f s", v.window_s);
  std::snprintf(line, sizeof line, "\n%-32s | %-53s |        %s\n", "", window, "since start");
  out += line;
  const char* const columns = "      n      p50      p90      p99    p99.9       max";
  std::snprintf(line, sizeof line, "%-32s | %s |        %s\n", "latency (us)", columns, columns);
  out += line;
  for (std::size_t k = 0; k < kLatencyStageCount; ++k) {
    if (is_can_stage(k) && !can) break;
    if (k == kBudgetStage || k == kFirstCanStage) out += std::string(32, '-') + "-+\n";
    std::snprintf(line, sizeof line, "%-32s | %s |        %s\n", latency_stages()[k].label, percentiles_cells(s.window[k]).c_str(),
                  percentiles_cells(s.since_start[k]).c_str());
    out += line;
  }
  out += "\nframe complete -> setpoint sent, last " + std::to_string(static_cast<int>(v.window_s)) + " s:\n";
  out += histogram_text(s);
  return out;
}

std::string format_latency_line(const LatencyView& v) {
  const LatencySnapshot& s = v.snapshot;
  const Percentiles& w = s.window[kBudgetStage];
  char line[400];
  std::snprintf(line, sizeof line,
                "t %6.1f s | triggers %" PRIu64 " setpoints %" PRIu64 " lost %" PRIu64 " | complete->setpoint last %.0f s: p50 %.1f p99 %.1f p99.9 %.1f max %.1f us | misses %" PRIu64 "%s",
                v.elapsed_s, s.counts.triggers, s.counts.setpoints, s.counts.telemetry_lost, v.window_s, w.p50_us, w.p99_us, w.p999_us,
                w.max_us, s.counts.deadline_misses, v.stopped ? " | stopped" : "");
  return line;
}

std::string format_latency_json(const LatencyView& v) {
  const LatencySnapshot& s = v.snapshot;
  const LatencyCounts& c = s.counts;
  std::string out = "{\n";
  char line[600];
  std::snprintf(line, sizeof line,
                "  \"source\": %s,\n  \"appliance_pid\": %d,\n  \"elapsed_s\": %.3f,\n  \"stopped\": %s,\n  \"window_s\": %.3f,\n"
                "  \"budget_us\": %.3f,\n  \"budget_stage\": \"%s\",\n",
                json_quote(v.source).c_str(), v.pid, v.elapsed_s, v.stopped ? "true" : "false", v.window_s, v.budget_us,
                latency_stages()[kBudgetStage].key);
  out += line;
  std::snprintf(line, sizeof line,
                "  \"counts\": {\"triggers\": %" PRIu64 ", \"setpoints\": %" PRIu64 ", \"frames\": %" PRIu64 ", \"triggers_partial\": %" PRIu64
                ", \"triggers_windowed\": %" PRIu64 ", \"triggers_unusable\": %" PRIu64 ", \"telemetry_lost\": %" PRIu64
                ", \"deadline_misses\": %" PRIu64 ", \"deadline_misses_window\": %" PRIu64 ", \"window_triggers\": %" PRIu64 "},\n",
                c.triggers, c.setpoints, c.frames, c.triggers_partial, c.triggers_windowed, c.triggers_unusable, c.telemetry_lost,
                c.deadline_misses, c.deadline_misses_window, c.window_triggers);
  out += line;
  std::snprintf(line, sizeof line,
                "  \"can\": {\"active\": %s, \"records\": %" PRIu64 ", \"records_lost\": %" PRIu64 ", \"sent\": %" PRIu64
                ", \"stamped\": %" PRIu64 ", \"without_stamp\": %" PRIu64 ", \"unmatched\": %" PRIu64 "},\n",
                c.can_active ? "true" : "false", c.can_tx, c.can_tx_lost, c.can_sent, c.can_stamped, can_without_stamp(c), c.can_unmatched);
  out += line;
  out += "  \"cameras\": [";
  for (std::size_t i = 0; i < v.cameras.size(); ++i) {
    const CameraHealth& k = v.cameras[i];
    std::snprintf(line, sizeof line,
                  "%s\n    {\"segment\": %s, \"frames\": %" PRIu64 ", \"incomplete\": %" PRIu64 ", \"underruns\": %" PRIu64
                  ", \"sensor_drops\": %" PRIu64 ", \"published\": %" PRIu64 ", \"pool_exhausted_drops\": %" PRIu64
                  ", \"ring_full_drops\": %" PRIu64 "}",
                  i == 0 ? "" : ",", json_quote(k.segment).c_str(), k.frames, k.incomplete, k.underruns, k.sensor_drops,
                  k.published, k.pool_exhausted_drops, k.ring_full_drops);
    out += line;
  }
  out += v.cameras.empty() ? "],\n" : "\n  ],\n";
  out += "  \"window_histogram_us\": {\"edges\": [";
  for (std::size_t b = 0; b < kHistogramEdgesUs.size(); ++b) out += (b ? ", " : "") + std::to_string(static_cast<int>(kHistogramEdgesUs[b]));
  out += "], \"counts\": [";
  for (std::size_t b = 0; b < s.window_histogram.size(); ++b) out += (b ? ", " : "") + std::to_string(s.window_histogram[b]);
  out += "]},\n  \"stages\": {\n";
  const std::size_t stages = can_stages_present(s) ? kLatencyStageCount : kFirstCanStage;
  for (std::size_t k = 0; k < stages; ++k) {
    out += "    \"" + std::string(latency_stages()[k].key) + "\": {\"window\": " + percentiles_json(s.window[k]) +
           ", \"since_start\": " + percentiles_json(s.since_start[k]) + "}" + (k + 1 < stages ? ",\n" : "\n");
  }
  out += "  }\n}\n";
  return out;
}

Result<void> write_text_atomically(const std::filesystem::path& file, const std::string& text) {
  const std::filesystem::path tmp = file.string() + ".tmp" + std::to_string(getpid());
  {
    std::ofstream out(tmp, std::ios::trunc);
    if (!out) return fail(tmp.string() + ": cannot write");
    out << text;
    if (!out.flush()) return fail(tmp.string() + ": write failed");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, file, ec);
  if (ec) return fail(file.string() + ": cannot replace: " + ec.message());
  return {};
}

std::string stage_csv_row(const TriggerRow& row) {
  const shm::StageTimestamps& t = row.stages;
  char line[320];
  std::snprintf(line, sizeof line, "%" PRIu64 ",%" PRIu64 ",%" PRIu64 ",%" PRIu64 ",%" PRIu64 ",%" PRIu64 ",%" PRIu64 ",%u,%u,%" PRIu64 ",%" PRIu64,
                t.frame_sequence, t.t_ns[0], t.t_ns[1], t.t_ns[2], t.t_ns[3], t.t_ns[4], t.t_ns[5], t.cameras_present, t.flags,
                row.setpoint_handed_ns, row.can_tx_ns);
  return line;
}

Result<std::vector<TriggerRow>> read_stage_csv(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) return fail(file.string() + ": cannot open");
  static constexpr const char* columns[] = {"seq", "trigger_ns", "exposure_ns", "frame_complete_ns", "detection_ns", "track_update_ns",
                                            "setpoint_ns", "cameras_present", "flags", "setpoint_handed_ns", "can_tx_ns"};
  std::vector<TriggerRow> rows;
  std::string line;
  int number = 0;
  int column_count = 11;
  while (std::getline(in, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const std::string where = file.string() + ":" + std::to_string(number) + ": ";
    if (number == 1) {
      if (line == kStageCsvHeaderWithoutCan) {
        column_count = 9;
      } else if (line != kStageCsvHeader) {
        return fail(where + "header must be '" + std::string(kStageCsvHeader) + "' (or without its last two columns), got '" + line + "'");
      }
      continue;
    }
    if (line.empty()) continue;
    std::uint64_t v[11] = {};
    const std::string of = " of " + std::to_string(column_count) + " columns";
    std::size_t start = 0;
    for (int col = 0; col < column_count; ++col) {
      const std::size_t comma = line.find(',', start);
      const bool last = col == column_count - 1;
      if (!last && comma == std::string::npos) return fail(where + "only " + std::to_string(col + 1) + of);
      if (last && comma != std::string::npos) return fail(where + "more than " + std::to_string(column_count) + " columns");
      const std::string_view cell(line.data() + start, (last ? line.size() : comma) - start);
      const auto [ptr, ec] = std::from_chars(cell.data(), cell.data() + cell.size(), v[col]);
      if (cell.empty() || ec != std::errc() || ptr != cell.data() + cell.size())
        return fail(where + "column " + columns[col] + ": '" + std::string(cell) + "' is not a non-negative integer");
      start = comma + 1;
    }
    if (v[7] > 0xFFFFFFFFull || v[8] > 0xFFFFFFFFull) return fail(where + "cameras_present/flags must fit in 32 bits");
    TriggerRow row;
    shm::StageTimestamps& t = row.stages;
    t.frame_sequence = v[0];
    for (int k = 0; k < 6; ++k) t.t_ns[k] = v[1 + k];
    t.cameras_present = static_cast<std::uint32_t>(v[7]);
    t.flags = static_cast<std::uint32_t>(v[8]);
    row.setpoint_handed_ns = v[9];
    row.can_tx_ns = v[10];
    if (!rows.empty() && t.frame_sequence <= rows.back().stages.frame_sequence)
      return fail(where + "seq " + std::to_string(t.frame_sequence) + " is not after the previous row's " +
                  std::to_string(rows.back().stages.frame_sequence));
    rows.push_back(row);
  }
  if (number == 0) return fail(file.string() + ": empty (no header)");
  return rows;
}

}  // namespace dartcatch::tools
