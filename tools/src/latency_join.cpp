#include "dartcatch/tools/latency_join.hpp"

#include <algorithm>

namespace dartcatch::tools {

namespace {

void attach(TriggerRow& row, const shm::CanTxStamp& stamp) {
  row.setpoint_handed_ns = stamp.handed_ns;
  row.can_tx_ns = stamp.tx_ns;
}

}  // namespace

// Early CAN TX records older than a trigger record that came since: theirs was lost.
void CanTxJoin::settle_waiting_can(std::uint64_t before_sequence) {
  while (!early_.empty() && early_.front().trigger_sequence < before_sequence) {
    ++unjoined_;
    early_.pop_front();
  }
}

void CanTxJoin::add(const shm::StageTimestamps& record) {
  settle_waiting_can(record.frame_sequence);
  TriggerRow row{record, 0, 0};
  if (!early_.empty() && early_.front().trigger_sequence == record.frame_sequence) {
    attach(row, early_.front());
    early_.pop_front();
    ++joined_;
  }
  newest_stage_sequence_ = record.frame_sequence;
  rows_.push_back(row);
}

void CanTxJoin::add(const shm::CanTxStamp& record) {
  newest_can_sequence_ = record.trigger_sequence;
  if (!newest_stage_sequence_ || record.trigger_sequence > *newest_stage_sequence_) {
    early_.push_back(record);  // its trigger's record is still to come
    return;
  }
  const auto it = std::lower_bound(rows_.begin(), rows_.end(), record.trigger_sequence,
                                   [](const TriggerRow& r, std::uint64_t seq) { return r.stages.frame_sequence < seq; });
  if (it == rows_.end() || it->stages.frame_sequence != record.trigger_sequence || it->can_tx_ns != 0) {
    ++unjoined_;  // its trigger's record was lost, or handed out already
    return;
  }
  attach(*it, record);
  ++joined_;
}

bool CanTxJoin::settled(const TriggerRow& row) const {
  if (finished_ || !can_active_ || rows_.size() > max_waiting_) return true;
  if ((row.stages.flags & shm::stage_flag_setpoint) == 0 || row.can_tx_ns != 0) return true;
  return newest_can_sequence_ && *newest_can_sequence_ > row.stages.frame_sequence;
}

std::optional<TriggerRow> CanTxJoin::next() {
  if (rows_.empty() || !settled(rows_.front())) return std::nullopt;
  TriggerRow row = rows_.front();
  rows_.pop_front();
  return row;
}

void CanTxJoin::finish() {
  finished_ = true;
  unjoined_ += early_.size();
  early_.clear();
}

}  // namespace dartcatch::tools
