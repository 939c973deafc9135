#pragma once
// What `dartcatch latency` shows and writes: the terminal view (redrawn in place), the JSON
// snapshot for scripts, and the per-trigger CSV of raw stage times (which the report mode and
// `--from-csv` read back).
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "dartcatch/drivers/error.hpp"
#include "dartcatch/shm/telemetry_ring.hpp"
#include "dartcatch/tools/latency_profile.hpp"

namespace dartcatch::tools {

// One camera segment's health, as its shm counters show it.
struct CameraHealth {
  std::string segment;
  std::uint64_t frames = 0, incomplete = 0, underruns = 0, sensor_drops = 0;  // CameraStreamCounters
  std::uint64_t published = 0, pool_exhausted_drops = 0, ring_full_drops = 0;  // SegmentCounters
};

struct LatencyView {
  std::string source;           // "/dartcatch" or the CSV file
  std::int32_t pid = 0;         // the appliance's, 0 offline
  double elapsed_s = 0;         // since the profiler started
  double window_s = 0, budget_us = 0;
  bool stopped = false;         // the appliance has gone (final figures)
  std::vector<CameraHealth> cameras;
  LatencySnapshot snapshot;
};

std::string format_latency_terminal(const LatencyView& v);
std::string format_latency_line(const LatencyView& v);  // one line, for a log rather than a terminal
std::string format_latency_json(const LatencyView& v);
// A JSON string literal of `s` (quoted, escaped).
std::string json_quote(const std::string& s);
// Writes through a temporary file and a rename, so a script never reads half a file.
Result<void> write_text_atomically(const std::filesystem::path& file, const std::string& text);

// Per-trigger CSV: the header line, then one line per trigger (its telemetry record and the
// two stamps of its CAN TX record, 0 without one).
inline constexpr const char* kStageCsvHeader =
    "seq,trigger_ns,exposure_ns,frame_complete_ns,detection_ns,track_update_ns,setpoint_ns,cameras_present,flags,"
    "setpoint_handed_ns,can_tx_ns";
// Files written before the CAN TX columns existed; still read.
inline constexpr const char* kStageCsvHeaderWithoutCan =
    "seq,trigger_ns,exposure_ns,frame_complete_ns,detection_ns,track_update_ns,setpoint_ns,cameras_present,flags";
std::string stage_csv_row(const TriggerRow& row);
// Reads such a file back; errors name file:line and the column.
Result<std::vector<TriggerRow>> read_stage_csv(const std::filesystem::path& file);

}  // namespace dartcatch::tools
