#pragma once
// The latency profiler's join of the two telemetry rings into one row per trigger, for the CSV
// and the report: the tracker's StageTimestamps and, with setpoints on CAN, the CAN TX record of
// the trigger's setpoint (same trigger sequence). The rings are read one after the other, so a
// CAN TX record may come before or after its trigger's record. A trigger's row is handed out
// (in trigger order) once nothing more can join it:
//   - it has no setpoint, or its CAN TX record has joined it, or the appliance has no CAN TX;
//   - a CAN TX record of a later trigger came: setpoints are sent, and stamped, in trigger
//     order, so this one's frame was never stamped (send failed, held and replaced, expired);
//   - more than `max_waiting` rows wait (a sink that stopped stamping), or finish().
// A CAN TX record whose trigger's record never comes (lost from the tracker's ring, or already
// handed out) is counted as unjoined. Not hot path: `dartcatch latency`.
#include <cstdint>
#include <deque>
#include <optional>

#include "dartcatch/shm/can_tx_ring.hpp"
#include "dartcatch/shm/telemetry_ring.hpp"
#include "dartcatch/tools/latency_profile.hpp"

namespace dartcatch::tools {

class CanTxJoin {
 public:
  explicit CanTxJoin(std::size_t max_waiting = 8192) : max_waiting_(max_waiting) {}

  // Whether the appliance's sink reports CAN TX stamps at all (CanTxCounters::active).
  void set_can_active(bool active) { can_active_ = active; }
  void add(const shm::StageTimestamps& record);  // in the tracker ring's order
  void add(const shm::CanTxStamp& record);       // in the CAN TX ring's order
  // The next row nothing more can join, in trigger order; after finish(), every row.
  std::optional<TriggerRow> next();
  void finish();

  std::uint64_t joined() const { return joined_; }
  std::uint64_t unjoined() const { return unjoined_; }
  std::size_t waiting() const { return rows_.size(); }

 private:
  bool settled(const TriggerRow& row) const;
  void settle_waiting_can(std::uint64_t before_sequence);

  std::size_t max_waiting_;
  bool can_active_ = false, finished_ = false;
  std::deque<TriggerRow> rows_;           // not handed out yet, in trigger order
  std::deque<shm::CanTxStamp> early_;     // CAN TX records ahead of their trigger's record
  std::optional<std::uint64_t> newest_stage_sequence_, newest_can_sequence_;
  std::uint64_t joined_ = 0, unjoined_ = 0;
};

}  // namespace dartcatch::tools
