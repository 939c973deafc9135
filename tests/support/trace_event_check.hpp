#pragma once
// Checks a Chrome trace-event JSON file (the "JSON Object Format" Perfetto and chrome://tracing
// read): a traceEvents array whose events all have ph, ts, pid, tid and name of the right types;
// complete events ("X") a dur >= 0; timed events in non-decreasing ts; and the "X" slices of each
// (pid, tid) not overlapping (a thread's slices must nest, and ours never nest). Returns the
// problems found (empty = valid) and counts what it saw.
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "json_value.hpp"

namespace dartcatch::test {

struct TraceStats {
  std::size_t complete = 0, instant = 0, metadata = 0;
  std::map<std::pair<int, int>, std::string> thread_names;  // (pid, tid) -> name
  std::map<std::pair<int, int>, std::size_t> slices_per_thread;
};

inline std::vector<std::string> check_trace_events(const std::string& text, TraceStats& stats) {
  std::vector<std::string> problems;
  JsonValue root;
  try {
    root = JsonParser::parse(text);
  } catch (const std::exception& e) {
    return {std::string("not JSON: ") + e.what()};
  }
  if (!root.has("traceEvents") || !root["traceEvents"].is_array()) return {"no traceEvents array"};
  double last_ts = -1e300;
  std::map<std::pair<int, int>, double> slice_end;
  std::size_t index = 0;
  for (const JsonValue& e : root["traceEvents"].array()) {
    const std::string where = "event " + std::to_string(index++) + ": ";
    if (!e.is_object()) {
      problems.push_back(where + "not an object");
      continue;
    }
    bool ok = true;
    for (const char* key : {"ph", "name"})
      if (!e.has(key) || !e[key].is_string()) problems.push_back(where + "missing string '" + key + "'"), ok = false;
    for (const char* key : {"ts", "pid", "tid"})
      if (!e.has(key) || !e[key].is_number()) problems.push_back(where + "missing number '" + key + "'"), ok = false;
    if (!ok) continue;
    const std::string ph = e["ph"].string();
    const auto thread = std::make_pair(static_cast<int>(e["pid"].number()), static_cast<int>(e["tid"].number()));
    const double ts = e["ts"].number();
    if (ph == "M") {
      ++stats.metadata;
      if (e["name"].string() == "thread_name") stats.thread_names[thread] = e["args"]["name"].string();
      continue;
    }
    if (ts < last_ts) problems.push_back(where + "ts " + std::to_string(ts) + " before the previous event's " + std::to_string(last_ts));
    last_ts = ts;
    if (ph == "X") {
      ++stats.complete;
      ++stats.slices_per_thread[thread];
      if (!e.has("dur") || !e["dur"].is_number() || e["dur"].number() < 0) {
        problems.push_back(where + "complete event without dur >= 0");
        continue;
      }
      const auto end = slice_end.find(thread);
      if (end != slice_end.end() && ts < end->second - 1e-3)
        problems.push_back(where + "slice starts at " + std::to_string(ts) + " before the thread's previous slice ends (" +
                           std::to_string(end->second) + ")");
      slice_end[thread] = ts + e["dur"].number();
    } else if (ph == "i" || ph == "I") {
      ++stats.instant;
    } else {
      problems.push_back(where + "unexpected phase '" + ph + "'");
    }
  }
  return problems;
}

}  // namespace dartcatch::test
