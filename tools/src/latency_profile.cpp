#include "dartcatch/tools/latency_profile.hpp"

#include <algorithm>
#include <bit>
#include <cmath>

namespace dartcatch::tools {

using P = StagePoint;
static_assert(static_cast<int>(P::setpoint_sent) == static_cast<int>(shm::Stage::setpoint_sent));
static_assert(static_cast<int>(P::setpoint_handed) == static_cast<int>(shm::Stage::count));

const std::array<LatencyStageSpec, kLatencyStageCount>& latency_stages() {
  static const std::array<LatencyStageSpec, kLatencyStageCount> stages = {{
      {"trigger_to_exposure", "trigger -> exposure start", P::trigger, P::exposure},
      {"exposure_to_frame_complete", "exposure -> frame complete", P::exposure, P::frame_complete},
      {"frame_complete_to_detection", "frame complete -> detection", P::frame_complete, P::detection_done},
      {"detection_to_track_update", "detection -> track update", P::detection_done, P::tracker_done},
      {"track_update_to_setpoint", "track update -> setpoint sent", P::tracker_done, P::setpoint_sent},
      {"frame_complete_to_setpoint", "frame complete -> setpoint sent", P::frame_complete, P::setpoint_sent},
      {"trigger_to_setpoint", "trigger -> setpoint sent", P::trigger, P::setpoint_sent},
      {"setpoint_to_can_tx", "setpoint sent -> CAN TX", P::setpoint_handed, P::can_tx},
      {"trigger_to_can_tx", "trigger -> CAN TX", P::trigger, P::can_tx},
  }};
  return stages;
}

std::uint64_t point_ns(const TriggerRow& row, StagePoint point) {
  if (point == P::setpoint_handed) return row.setpoint_handed_ns;
  if (point == P::can_tx) return row.can_tx_ns;
  return row.stages.t_ns[static_cast<int>(point)];
}

std::int64_t stage_interval_ns(const TriggerRow& row, const LatencyStageSpec& spec) {
  const std::uint64_t a = point_ns(row, spec.from);
  const std::uint64_t b = point_ns(row, spec.to);
  if (a == 0 || b == 0 || b < a) return -1;
  return static_cast<std::int64_t>(b - a);
}

TriggerRow can_tx_row(const shm::CanTxStamp& stamp) {
  TriggerRow row;
  row.stages.frame_sequence = stamp.trigger_sequence;
  row.stages.t_ns[static_cast<int>(shm::Stage::trigger)] = stamp.trigger_ns;
  row.setpoint_handed_ns = stamp.handed_ns;
  row.can_tx_ns = stamp.tx_ns;
  return row;
}

double percentile_sorted_us(const std::vector<std::int64_t>& sorted, double q) {
  if (sorted.empty()) return 0.0;
  const auto n = static_cast<double>(sorted.size());
  const auto rank = static_cast<std::size_t>(std::max(1.0, std::ceil(q * n)));
  return 1e-3 * static_cast<double>(sorted[std::min(rank, sorted.size()) - 1]);
}

bool can_stages_present(const LatencySnapshot& s) {
  return s.counts.can_active || s.counts.can_tx > 0 || s.since_start[kFirstCanStage].count > 0 ||
         s.since_start[kFirstCanStage + 1].count > 0;
}

std::uint64_t can_without_stamp(const LatencyCounts& c) { return c.can_sent > c.can_stamped ? c.can_sent - c.can_stamped : 0; }

LatencyProfile::LatencyProfile(double window_s, double budget_us, int cameras)
    : window_ns_(static_cast<std::int64_t>(window_s * 1e9)), budget_us_(budget_us), cameras_(cameras) {}

void LatencyProfile::add_row(std::deque<Row>& window, const Row& row) {
  for (std::size_t s = 0; s < kLatencyStageCount; ++s) {
    if (row.ns[s] >= 0) total_[s].add(row.ns[s]);
  }
  window.push_back(row);
  newest_trigger_ns_ = std::max(newest_trigger_ns_, row.trigger_ns);
  // Both windows end at the newest trigger; records come in trigger order within each.
  for (std::deque<Row>* w : {&window_, &can_window_}) {
    while (!w->empty() && w->front().trigger_ns < newest_trigger_ns_ - window_ns_) w->pop_front();
  }
}

void LatencyProfile::add_can_tx(const shm::CanTxStamp& stamp) {
  ++counts_.can_tx;
  const TriggerRow r = can_tx_row(stamp);
  Row row{static_cast<std::int64_t>(stamp.trigger_ns), {}};
  for (std::size_t s = 0; s < kLatencyStageCount; ++s) row.ns[s] = is_can_stage(s) ? stage_interval_ns(r, latency_stages()[s]) : -1;
  add_row(can_window_, row);
}

void LatencyProfile::set_can_counts(bool active, std::uint64_t sent, std::uint64_t stamped, std::uint64_t unmatched) {
  counts_.can_active = active;
  counts_.can_sent = sent;
  counts_.can_stamped = stamped;
  counts_.can_unmatched = unmatched;
}

void LatencyProfile::add(const shm::StageTimestamps& t) {
  ++counts_.triggers;
  const int present = std::popcount(t.cameras_present);
  counts_.frames += static_cast<std::uint64_t>(present);
  if (present < cameras_) ++counts_.triggers_partial;
  if ((t.flags & shm::stage_flag_setpoint) != 0) ++counts_.setpoints;
  if ((t.flags & shm::stage_flag_windowed) != 0) ++counts_.triggers_windowed;
  if ((t.flags & shm::stage_flag_unusable) != 0) ++counts_.triggers_unusable;
  Row row{static_cast<std::int64_t>(t.t_ns[static_cast<int>(shm::Stage::trigger)]), {}};
  for (std::size_t s = 0; s < kLatencyStageCount; ++s) row.ns[s] = is_can_stage(s) ? -1 : stage_interval_ns(t, latency_stages()[s]);
  if (row.ns[kBudgetStage] >= 0 && 1e-3 * static_cast<double>(row.ns[kBudgetStage]) > budget_us_) ++counts_.deadline_misses;
  add_row(window_, row);
}

LatencySnapshot LatencyProfile::snapshot() const {
  LatencySnapshot s;
  s.counts = counts_;
  s.counts.window_triggers = window_.size();
  std::vector<std::int64_t> values;
  values.reserve(window_.size());
  for (std::size_t k = 0; k < kLatencyStageCount; ++k) {
    values.clear();
    for (const Row& r : is_can_stage(k) ? can_window_ : window_)
      if (r.ns[k] >= 0) values.push_back(r.ns[k]);
    std::sort(values.begin(), values.end());
    Percentiles& w = s.window[k];
    w.count = values.size();
    w.p50_us = percentile_sorted_us(values, 0.50);
    w.p90_us = percentile_sorted_us(values, 0.90);
    w.p99_us = percentile_sorted_us(values, 0.99);
    w.p999_us = percentile_sorted_us(values, 0.999);
    w.max_us = values.empty() ? 0.0 : 1e-3 * static_cast<double>(values.back());
    if (k == kBudgetStage) {
      for (const std::int64_t v : values) {
        const double us = 1e-3 * static_cast<double>(v);
        if (us > budget_us_) ++s.counts.deadline_misses_window;
        const auto bin = std::upper_bound(kHistogramEdgesUs.begin(), kHistogramEdgesUs.end(), us) - kHistogramEdgesUs.begin();
        ++s.window_histogram[static_cast<std::size_t>(bin)];
      }
    }
    const rt::LatencyHistogram& h = total_[k];
    Percentiles& t = s.since_start[k];
    t.count = h.count();
    t.p50_us = h.percentile_us(0.50);
    t.p90_us = h.percentile_us(0.90);
    t.p99_us = h.percentile_us(0.99);
    t.p999_us = h.percentile_us(0.999);
    t.max_us = h.max_us();
  }
  return s;
}

}  // namespace dartcatch::tools
