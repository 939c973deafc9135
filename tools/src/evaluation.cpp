#include "dartcatch/tools/evaluation.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <map>

namespace dartcatch::tools {

namespace {
// A track belongs to the throw whose true impact time is nearest its final predicted impact
// time, if within this tolerance and the track's first estimate came during that throw.
constexpr std::int64_t kMatchToleranceNs = 40'000'000;
constexpr std::int64_t kMaxFlightNs = 1'500'000'000;

double nees(const PredictionRow& p, const Eigen::Vector2d& truth) {
  Eigen::Matrix2d cov;
  cov << p.cov_xx, p.cov_xy, p.cov_xy, p.cov_yy;
  const Eigen::Vector2d e = Eigen::Vector2d(p.x, p.y) - truth;
  return e.dot(cov.ldlt().solve(e));
}

double error_of(const PredictionRow& p, const Eigen::Vector2d& truth) {
  return (Eigen::Vector2d(p.x, p.y) - truth).norm();
}

// What the robot was sent for this throw: at each step (t_ns) before the impact, the estimate of
// the throw's tracks with the most measurements, the rule rt::form_setpoint applies (ties: the
// lower track id, the older trajectory). So a track that broke and restarted is scored by the estimates
// of the track that carried on, not by its dead one's last.
std::vector<PredictionRow> setpoint_stream(const std::map<int, std::vector<PredictionRow>>& tracks,
                                           const std::vector<int>& ids, std::int64_t impact_ns) {
  std::map<std::int64_t, PredictionRow> by_step;
  for (int id : ids) {
    for (const PredictionRow& p : tracks.at(id)) {
      if (p.t_ns >= impact_ns) continue;
      const auto [at, inserted] = by_step.try_emplace(p.t_ns, p);
      if (!inserted && p.n_meas > at->second.n_meas) at->second = p;
    }
  }
  std::vector<PredictionRow> out;
  out.reserve(by_step.size());
  for (const auto& [t_ns, p] : by_step) out.push_back(p);
  return out;
}
}  // namespace

Percentiles percentiles(std::vector<double> values) {
  Percentiles out;
  out.count = static_cast<int>(values.size());
  if (values.empty()) return out;
  std::sort(values.begin(), values.end());
  // Linear interpolation between order statistics (numpy's default).
  const auto at = [&](double q) {
    const double pos = q * static_cast<double>(values.size() - 1);
    const auto lo = static_cast<std::size_t>(std::floor(pos));
    const std::size_t hi = std::min(lo + 1, values.size() - 1);
    return values[lo] + (values[hi] - values[lo]) * (pos - static_cast<double>(lo));
  };
  out.median = at(0.5);
  out.p90 = at(0.9);
  return out;
}

Evaluation evaluate(const std::vector<ImpactRow>& impacts, const std::vector<PredictionRow>& predictions) {
  std::map<int, std::vector<PredictionRow>> tracks;
  for (const PredictionRow& p : predictions) tracks[p.track].push_back(p);
  for (auto& [id, rows] : tracks) {
    std::stable_sort(rows.begin(), rows.end(), [](const auto& a, const auto& b) { return a.t_ns < b.t_ns; });
  }

  Evaluation ev;
  // Candidate tracks per throw; the main one is the track with the most estimates.
  std::map<std::size_t, std::vector<int>> matched;
  for (const auto& [id, rows] : tracks) {
    const std::int64_t predicted_impact = rows.back().t_impact_ns;
    std::optional<std::size_t> best;
    std::int64_t best_dt = kMatchToleranceNs + 1;
    for (std::size_t i = 0; i < impacts.size(); ++i) {
      const std::int64_t dt = std::llabs(predicted_impact - impacts[i].t_ns);
      const bool during = rows.front().t_ns <= impacts[i].t_ns && rows.front().t_ns >= impacts[i].t_ns - kMaxFlightNs;
      if (during && dt < best_dt) {
        best_dt = dt;
        best = i;
      }
    }
    if (best) {
      matched[*best].push_back(id);
    } else {
      ev.false_track_ids.push_back(id);
    }
  }

  for (std::size_t i = 0; i < impacts.size(); ++i) {
    ThrowEvaluation t;
    t.throw_id = impacts[i].throw_id;
    t.impact_ns = impacts[i].t_ns;
    t.truth = {impacts[i].x, impacts[i].y};
    const auto it = matched.find(i);
    if (it != matched.end()) {
      int main = it->second.front();
      for (int id : it->second) {
        if (tracks[id].size() > tracks[main].size()) main = id;
      }
      for (int id : it->second) {
        if (id == main) continue;
        ev.false_track_ids.push_back(id);
        ev.duplicate_track_ids.push_back(id);
      }
      t.estimates = setpoint_stream(tracks, it->second, t.impact_ns);
      if (!t.estimates.empty()) {
        t.track = main;
        const PredictionRow& first = t.estimates.front();
        const PredictionRow& last = t.estimates.back();
        t.first_lead_ms = static_cast<double>(t.impact_ns - first.t_ns) * 1e-6;
        t.last_lead_ms = static_cast<double>(t.impact_ns - last.t_ns) * 1e-6;
        t.last_error_m = error_of(last, t.truth);
        t.measurements = last.n_meas;
        t.last_time_error_ms = static_cast<double>(last.t_impact_ns - t.impact_ns) * 1e-6;
        t.last_nees = nees(last, t.truth);
        for (const PredictionRow& p : t.estimates) {
          const std::int64_t lead = t.impact_ns - p.t_ns;
          if (lead >= 100'000'000) t.error_100ms_m = error_of(p, t.truth);
          if (lead >= 150'000'000) t.error_150ms_m = error_of(p, t.truth);
        }
      }
    }
    ev.throws.push_back(std::move(t));
  }
  std::sort(ev.false_track_ids.begin(), ev.false_track_ids.end());
  std::sort(ev.duplicate_track_ids.begin(), ev.duplicate_track_ids.end());

  EvaluationSummary& s = ev.summary;
  s.throws = static_cast<int>(ev.throws.size());
  s.false_tracks = static_cast<int>(ev.false_track_ids.size());
  s.duplicate_tracks = static_cast<int>(ev.duplicate_track_ids.size());
  std::vector<double> last, e100, e150, lead, meas, time_error;
  double nees_sum = 0.0;
  int inside = 0;
  for (const ThrowEvaluation& t : ev.throws) {
    if (t.track == 0) continue;
    ++s.tracked;
    last.push_back(*t.last_error_m * 100.0);
    if (t.error_100ms_m) e100.push_back(*t.error_100ms_m * 100.0);
    if (t.error_150ms_m) e150.push_back(*t.error_150ms_m * 100.0);
    lead.push_back(*t.first_lead_ms);
    meas.push_back(t.measurements);
    time_error.push_back(std::abs(*t.last_time_error_ms));
    nees_sum += *t.last_nees;
    if (*t.last_nees <= 1.0) ++inside;  // inside the 1σ ellipse
  }
  s.last_error_cm = percentiles(last);
  s.error_100ms_cm = percentiles(e100);
  s.error_150ms_cm = percentiles(e150);
  s.first_lead_ms = percentiles(lead);
  s.measurements = percentiles(meas);
  s.last_time_error_ms = percentiles(time_error);
  if (s.tracked > 0) {
    s.mean_last_nees = nees_sum / s.tracked;
    s.inside_1sigma = static_cast<double>(inside) / s.tracked;
  }
  return ev;
}

}  // namespace dartcatch::tools
