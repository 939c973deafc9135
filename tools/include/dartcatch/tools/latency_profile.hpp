#pragma once
// The latency profiler's arithmetic: per-stage latencies of processed triggers (the tracker's
// telemetry records, shm::StageTimestamps), percentiles over a sliding window of trigger time and
// since start, deadline misses against a budget, and the trigger counts. Not hot path: it runs
// in `dartcatch latency`, another process, and may allocate.
#include <array>
#include <cstdint>
#include <deque>
#include <string>
#include <vector>

#include "dartcatch/rt/pipeline/latency_histogram.hpp"
#include "dartcatch/shm/telemetry_ring.hpp"

namespace dartcatch::tools {

// One measured interval between two stage stamps of a trigger.
struct LatencyStageSpec {
  const char* key;    // JSON/CSV name: "frame_complete_to_setpoint"
  const char* label;  // terminal: "frame complete -> setpoint sent"
  shm::Stage from, to;
};

inline constexpr std::size_t kLatencyStageCount = 7;
// Stage by stage along the path, then the two end-to-end spans; kBudgetStage is what
// --budget-us is held against.
const std::array<LatencyStageSpec, kLatencyStageCount>& latency_stages();
inline constexpr std::size_t kBudgetStage = 5;  // frame complete -> setpoint sent

struct Percentiles {
  std::uint64_t count = 0;
  double p50_us = 0, p90_us = 0, p99_us = 0, p999_us = 0, max_us = 0;
};

struct LatencyCounts {
  std::uint64_t triggers = 0;          // telemetry records: triggers the tracker processed
  std::uint64_t setpoints = 0;         // of them with a setpoint handed to the sink
  std::uint64_t frames = 0;            // camera frames in those triggers
  std::uint64_t triggers_partial = 0;  // without every camera's frame
  std::uint64_t triggers_windowed = 0;  // every frame an ROI window
  std::uint64_t triggers_unusable = 0;  // with an incomplete frame
  std::uint64_t telemetry_lost = 0;    // records overwritten before the profiler read them
  std::uint64_t deadline_misses = 0;   // kBudgetStage above the budget, since start
  std::uint64_t deadline_misses_window = 0;
  std::uint64_t window_triggers = 0;   // records in the sliding window
};

struct LatencySnapshot {
  LatencyCounts counts;
  std::array<Percentiles, kLatencyStageCount> window{}, since_start{};
  // The budget stage's window values in log-spaced bins (edges in kHistogramEdgesUs).
  std::array<std::uint64_t, 10> window_histogram{};
};
inline constexpr std::array<double, 9> kHistogramEdgesUs = {25, 50, 100, 200, 500, 1000, 2000, 5000, 10000};

// The interval of `spec` in ns for one record, or -1 when a stamp is missing or out of order.
std::int64_t stage_interval_ns(const shm::StageTimestamps& t, const LatencyStageSpec& spec);

class LatencyProfile {
 public:
  LatencyProfile(double window_s, double budget_us, int cameras);

  void add(const shm::StageTimestamps& record);
  void add_lost(std::uint64_t records) { counts_.telemetry_lost += records; }
  void set_cameras(int cameras) { cameras_ = cameras; }
  LatencySnapshot snapshot() const;
  double window_s() const { return 1e-9 * static_cast<double>(window_ns_); }
  double budget_us() const { return budget_us_; }

 private:
  struct Row {
    std::int64_t trigger_ns;
    std::array<std::int64_t, kLatencyStageCount> ns;  // -1 = not reached
  };
  std::int64_t window_ns_;
  double budget_us_;
  int cameras_;
  LatencyCounts counts_;
  std::array<rt::LatencyHistogram, kLatencyStageCount> total_{};
  std::deque<Row> window_;
};

// Nearest-rank percentile of sorted values (ns), in µs.
double percentile_sorted_us(const std::vector<std::int64_t>& sorted, double q);

}  // namespace dartcatch::tools
