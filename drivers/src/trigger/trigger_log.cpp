#include "dartcatch/drivers/trigger/trigger_log.hpp"

#include <charconv>
#include <cinttypes>
#include <cstdio>
#include <fstream>
#include <optional>
#include <string_view>

namespace dartcatch::trigger {

namespace {

constexpr const char* kColumns[] = {"seq", "host_ns", "uncertainty_ns", "device_ns", "source", "quality"};

std::optional<TriggerSourceKind> parse_source(std::string_view s) {
  for (const auto k : {TriggerSourceKind::simulated, TriggerSourceKind::gpio, TriggerSourceKind::usb_controller, TriggerSourceKind::replay})
    if (s == to_string(k)) return k;
  return std::nullopt;
}

std::optional<TimestampQuality> parse_quality(std::string_view s) {
  for (const auto q : {TimestampQuality::scheduled, TimestampQuality::device_mapped, TimestampQuality::measured_edge})
    if (s == to_string(q)) return q;
  return std::nullopt;
}

}  // namespace

std::string trigger_log_row(const TriggerEvent& e) {
  char line[200];
  std::snprintf(line, sizeof line, "%" PRId64 ",%" PRId64 ",%" PRId64 ",%" PRId64 ",%s,%s", e.sequence, e.host_ns, e.uncertainty_ns,
                e.device_ns, to_string(e.source), to_string(e.quality));
  return line;
}

Result<std::vector<TriggerEvent>> read_trigger_log(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) return fail(file.string() + ": cannot open the trigger log");
  std::vector<TriggerEvent> events;
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const std::string where = file.string() + ":" + std::to_string(number) + ": ";
    if (number == 1) {
      if (line != kTriggerLogHeader)
        return fail(where + "header must be '" + std::string(kTriggerLogHeader) + "', got '" + line + "'");
      continue;
    }
    if (line.empty()) continue;
    std::string_view cells[6];
    std::size_t start = 0;
    for (int col = 0; col < 6; ++col) {
      const std::size_t comma = line.find(',', start);
      const bool last = col == 5;
      if (!last && comma == std::string::npos) return fail(where + std::to_string(col + 1) + " columns, a trigger log line has 6");
      if (last && comma != std::string::npos) return fail(where + "more than 6 columns");
      cells[col] = std::string_view(line).substr(start, (last ? line.size() : comma) - start);
      start = comma + 1;
    }
    std::int64_t v[4] = {};
    for (int col = 0; col < 4; ++col) {
      const std::string_view c = cells[col];
      const auto [ptr, ec] = std::from_chars(c.data(), c.data() + c.size(), v[col]);
      if (c.empty() || ec != std::errc() || ptr != c.data() + c.size())
        return fail(where + "column " + kColumns[col] + ": '" + std::string(c) + "' is not an integer");
      const std::int64_t lowest = col == 3 ? -1 : 0;
      if (v[col] < lowest)
        return fail(where + "column " + kColumns[col] + ": " + std::to_string(v[col]) + " must be >= " + std::to_string(lowest));
    }
    const auto source = parse_source(cells[4]);
    if (!source) return fail(where + "column source: '" + std::string(cells[4]) + "' is not one of simulated, gpio, usb, replay");
    const auto quality = parse_quality(cells[5]);
    if (!quality)
      return fail(where + "column quality: '" + std::string(cells[5]) + "' is not one of scheduled, device-mapped, measured-edge");
    TriggerEvent e;
    e.sequence = v[0];
    e.host_ns = v[1];
    e.uncertainty_ns = v[2];
    e.device_ns = v[3];
    e.source = *source;
    e.quality = *quality;
    if (!events.empty()) {
      if (e.sequence <= events.back().sequence)
        return fail(where + "seq " + std::to_string(e.sequence) + " is not above the previous line's " + std::to_string(events.back().sequence));
      if (e.host_ns <= events.back().host_ns)
        return fail(where + "host_ns " + std::to_string(e.host_ns) + " is not after the previous line's " + std::to_string(events.back().host_ns));
    }
    events.push_back(e);
  }
  if (number == 0) return fail(file.string() + ": empty file (no header)");
  if (events.empty()) return fail(file.string() + ": no events after the header");
  return events;
}

}  // namespace dartcatch::trigger
