#include "dartcatch/tools/latency_profile.hpp"

#include <algorithm>
#include <bit>
#include <cmath>

namespace dartcatch::tools {

using shm::Stage;

const std::array<LatencyStageSpec, kLatencyStageCount>& latency_stages() {
  static const std::array<LatencyStageSpec, kLatencyStageCount> stages = {{
      {"trigger_to_exposure", "trigger -> exposure start", Stage::trigger, Stage::exposure},
      {"exposure_to_frame_complete", "exposure -> frame complete", Stage::exposure, Stage::frame_complete},
      {"frame_complete_to_detection", "frame complete -> detection", Stage::frame_complete, Stage::detection_done},
      {"detection_to_track_update", "detection -> track update", Stage::detection_done, Stage::tracker_done},
      {"track_update_to_setpoint", "track update -> setpoint sent", Stage::tracker_done, Stage::setpoint_sent},
      {"frame_complete_to_setpoint", "frame complete -> setpoint sent", Stage::frame_complete, Stage::setpoint_sent},
      {"trigger_to_setpoint", "trigger -> setpoint sent", Stage::trigger, Stage::setpoint_sent},
  }};
  return stages;
}

std::int64_t stage_interval_ns(const shm::StageTimestamps& t, const LatencyStageSpec& spec) {
  const std::uint64_t a = t.t_ns[static_cast<int>(spec.from)];
  const std::uint64_t b = t.t_ns[static_cast<int>(spec.to)];
  if (a == 0 || b == 0 || b < a) return -1;
  return static_cast<std::int64_t>(b - a);
}

double percentile_sorted_us(const std::vector<std::int64_t>& sorted, double q) {
  if (sorted.empty()) return 0.0;
  const auto n = static_cast<double>(sorted.size());
  const auto rank = static_cast<std::size_t>(std::max(1.0, std::ceil(q * n)));
  return 1e-3 * static_cast<double>(sorted[std::min(rank, sorted.size()) - 1]);
}

LatencyProfile::LatencyProfile(double window_s, double budget_us, int cameras)
    : window_ns_(static_cast<std::int64_t>(window_s * 1e9)), budget_us_(budget_us), cameras_(cameras) {}

void LatencyProfile::add(const shm::StageTimestamps& t) {
  ++counts_.triggers;
  const int present = std::popcount(t.cameras_present);
  counts_.frames += static_cast<std::uint64_t>(present);
  if (present < cameras_) ++counts_.triggers_partial;
  if ((t.flags & shm::stage_flag_setpoint) != 0) ++counts_.setpoints;
  if ((t.flags & shm::stage_flag_windowed) != 0) ++counts_.triggers_windowed;
  if ((t.flags & shm::stage_flag_unusable) != 0) ++counts_.triggers_unusable;
  Row row{static_cast<std::int64_t>(t.t_ns[static_cast<int>(Stage::trigger)]), {}};
  for (std::size_t s = 0; s < kLatencyStageCount; ++s) {
    row.ns[s] = stage_interval_ns(t, latency_stages()[s]);
    if (row.ns[s] >= 0) total_[s].add(row.ns[s]);
  }
  if (row.ns[kBudgetStage] >= 0 && 1e-3 * static_cast<double>(row.ns[kBudgetStage]) > budget_us_) ++counts_.deadline_misses;
  window_.push_back(row);
  // The window ends at the newest trigger; records come in trigger order.
  while (!window_.empty() && window_.front().trigger_ns < row.trigger_ns - window_ns_) window_.pop_front();
}

LatencySnapshot LatencyProfile::snapshot() const {
  LatencySnapshot s;
  s.counts = counts_;
  s.counts.window_triggers = window_.size();
  std::vector<std::int64_t> values;
  values.reserve(window_.size());
  for (std::size_t k = 0; k < kLatencyStageCount; ++k) {
    values.clear();
    for (const Row& r : window_)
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
