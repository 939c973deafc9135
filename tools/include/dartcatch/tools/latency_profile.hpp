#pragma once
// The latency profiler's arithmetic: per-stage latencies of processed triggers (the tracker's
// telemetry records, shm::StageTimestamps, and the CAN sink's transmit stamps, shm::CanTxStamp),
// percentiles over a sliding window of trigger time and since start, deadline misses against a
// budget, and the trigger counts. Not hot path: it runs in `dartcatch latency`, another
// process, and may allocate.
#include <array>
#include <cstdint>
#include <deque>
#include <string>
#include <vector>

#include "dartcatch/rt/pipeline/latency_histogram.hpp"
#include "dartcatch/shm/can_tx_ring.hpp"
#include "dartcatch/shm/telemetry_ring.hpp"

namespace dartcatch::tools {

// One trigger as the profiler sees it: the tracker's record and, with setpoints on CAN, the
// transmit stamp of its setpoint's frame (joined by trigger sequence, latency_join.hpp).
struct TriggerRow {
  shm::StageTimestamps stages;
  std::uint64_t setpoint_handed_ns = 0;  // CanTxStamp::handed_ns; 0: no CAN TX record
  std::uint64_t can_tx_ns = 0;           // CanTxStamp::tx_ns; 0: no CAN TX record
};

// The instants of a trigger: the tracker's six stamps (shm::Stage, same order), then the two of
// its CAN TX record. "Setpoint sent" (the tracker's stamp) is taken after offer() returned; with
// CAN that already includes the send() in which the kernel stamped the frame, so the CAN stage
// starts where the tracker handed the setpoint over (Setpoint::made_ns, just before offer()).
enum class StagePoint : std::uint8_t {
  trigger, exposure, frame_complete, detection_done, tracker_done, setpoint_sent, setpoint_handed, can_tx
};
std::uint64_t point_ns(const TriggerRow& row, StagePoint point);  // 0: not reached / not known

// One measured interval between two instants of a trigger.
struct LatencyStageSpec {
  const char* key;    // JSON/CSV name: "frame_complete_to_setpoint"
  const char* label;  // terminal: "frame complete -> setpoint sent"
  StagePoint from, to;
};

inline constexpr std::size_t kLatencyStageCount = 9;
// Stage by stage along the path, then the two end-to-end spans, then the two CAN TX stages
// (present with setpoints on CAN only); kBudgetStage is what --budget-us is held against.
const std::array<LatencyStageSpec, kLatencyStageCount>& latency_stages();
inline constexpr std::size_t kBudgetStage = 5;     // frame complete -> setpoint sent
inline constexpr std::size_t kFirstCanStage = 7;   // setpoint sent -> CAN TX, trigger -> CAN TX
inline constexpr bool is_can_stage(std::size_t k) { return k >= kFirstCanStage; }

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
  // setpoints: can — the CAN TX ring (docs/latency.md, "CAN TX")
  bool can_active = false;             // the appliance's sink reports transmit stamps
  std::uint64_t can_tx = 0;            // CAN TX records read (setpoint frames with a stamp)
  std::uint64_t can_tx_lost = 0;       // CAN TX records overwritten before the profiler read them
  std::uint64_t can_sent = 0;          // the sink's counts as in the segment: frames sent,
  std::uint64_t can_stamped = 0;       //   of them stamped (one record each),
  std::uint64_t can_unmatched = 0;     //   stamps whose frame was no longer on record
};

struct LatencySnapshot {
  LatencyCounts counts;
  std::array<Percentiles, kLatencyStageCount> window{}, since_start{};
  // The budget stage's window values in log-spaced bins (edges in kHistogramEdgesUs).
  std::array<std::uint64_t, 10> window_histogram{};
};
inline constexpr std::array<double, 9> kHistogramEdgesUs = {25, 50, 100, 200, 500, 1000, 2000, 5000, 10000};

// The interval of `spec` in ns for one trigger, or -1 when a stamp is missing or out of order.
std::int64_t stage_interval_ns(const TriggerRow& row, const LatencyStageSpec& spec);
inline std::int64_t stage_interval_ns(const shm::StageTimestamps& t, const LatencyStageSpec& spec) {
  return stage_interval_ns(TriggerRow{t, 0, 0}, spec);
}
// A CAN TX record as the instants it knows (trigger, handed, transmitted).
TriggerRow can_tx_row(const shm::CanTxStamp& stamp);

class LatencyProfile {
 public:
  LatencyProfile(double window_s, double budget_us, int cameras);

  // The tracker's record of a trigger: every stage but the CAN ones.
  void add(const shm::StageTimestamps& record);
  // A CAN TX record: the CAN stages, from its own stamps (it carries the trigger's time), so
  // they count as soon as it is read, whichever of the two rings is read first.
  void add_can_tx(const shm::CanTxStamp& record);
  void add_lost(std::uint64_t records) { counts_.telemetry_lost += records; }
  void add_can_tx_lost(std::uint64_t records) { counts_.can_tx_lost += records; }
  // The sink's counts from the segment (CanTxCounters), shown as they are.
  void set_can_counts(bool active, std::uint64_t sent, std::uint64_t stamped, std::uint64_t unmatched);
  void set_cameras(int cameras) { cameras_ = cameras; }
  LatencySnapshot snapshot() const;
  double window_s() const { return 1e-9 * static_cast<double>(window_ns_); }
  double budget_us() const { return budget_us_; }

 private:
  struct Row {
    std::int64_t trigger_ns;
    std::array<std::int64_t, kLatencyStageCount> ns;  // -1 = not reached
  };
  void add_row(std::deque<Row>& window, const Row& row);
  std::int64_t window_ns_;
  double budget_us_;
  int cameras_;
  LatencyCounts counts_;
  std::array<rt::LatencyHistogram, kLatencyStageCount> total_{};
  // Each in its ring's order, so each is in trigger order; both end at the newest trigger seen.
  std::deque<Row> window_, can_window_;
  std::int64_t newest_trigger_ns_ = 0;
};

// The CAN TX stages are shown (terminal, JSON, report) when the appliance's sink reports transmit
// stamps, or when any CAN TX record was read (offline, from a CSV); absent otherwise.
bool can_stages_present(const LatencySnapshot& s);
// Setpoint frames the sink sent whose transmit stamp it has not matched (yet, while running).
std::uint64_t can_without_stamp(const LatencyCounts& c);

// Nearest-rank percentile of sorted values (ns), in µs.
double percentile_sorted_us(const std::vector<std::int64_t>& sorted, double q);

}  // namespace dartcatch::tools
