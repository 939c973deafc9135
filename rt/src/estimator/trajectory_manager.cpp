#include "dartcatch/rt/estimator/trajectory_manager.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace dartcatch::rt {

namespace {
// A trajectory whose predicted z is this far behind the board plane has hit (or missed) it.
constexpr double kPastBoardZ = -0.05;

double seconds(std::int64_t ns) { return static_cast<double>(ns) * 1e-9; }
}  // namespace

TrajectoryManager::TrajectoryManager(const TrackerConfig& config) : config_(config) {}

std::size_t TrajectoryManager::trajectory_count() const { return count_; }

TrajectoryView TrajectoryManager::trajectory(std::size_t index) const {
  TrajectoryView view;
  if (index >= count_) return view;
  const Trajectory& t = trajectories_[index];
  view.id = t.id;
  view.measurements = t.measurements;
  view.initialised = t.initialised;
  view.state = t.filter.state();
  view.covariance = t.filter.covariance();
  view.last_update_ns = t.last_update_ns;
  return view;
}

void TrajectoryManager::age_out(std::int64_t step_ns) {
  std::array<bool, kMaxTrajectories> drop{};
  for (std::size_t s = 0; s < count_; ++s) {
    const Trajectory& t = trajectories_[s];
    if (step_ns - t.last_update_ns > config_.max_silence_ns) {
      drop[s] = true;
    } else if (t.initialised) {
      // Only the mean is needed, and z is linear in time.
      const State6& x = t.filter.state();
      drop[s] = x[2] + x[5] * seconds(step_ns - t.filter.time_ns()) < kPastBoardZ;
    }
  }
  compact(drop);
}

void TrajectoryManager::compact(const std::array<bool, kMaxTrajectories>& drop) {
  std::size_t kept = 0;
  for (std::size_t s = 0; s < count_; ++s) {
    if (drop[s]) continue;
    if (kept != s) trajectories_[kept] = trajectories_[s];
    ++kept;
  }
  count_ = kept;
}

int TrajectoryManager::nearest_in_gate(const BallisticFilter& filter,
                                       std::span<const Measurement3d> measurements) const {
  int best = -1;
  double best_d2 = config_.gate_chi2;
  for (std::size_t i = 0; i < measurements.size(); ++i) {
    BallisticFilter predicted = filter;
    predicted.predict_to(measurements[i].t_ns);
    const double d2 = predicted.mahalanobis2(measurements[i].position, measurements[i].covariance);
    if (d2 < best_d2) {
      best_d2 = d2;
      best = static_cast<int>(i);
    }
  }
  return best;
}

int TrajectoryManager::nearest_second_point(const Trajectory& tentative,
                                            std::span<const Measurement3d> measurements,
                                            std::span<const bool> offered) const {
  int best = -1;
  double best_distance = std::numeric_limits<double>::infinity();
  const Measurement3d& first = tentative.first;
  for (std::size_t i = 0; i < measurements.size(); ++i) {
    if (!offered[i]) continue;
    const Measurement3d& m = measurements[i];
    const double dt = seconds(m.t_ns - first.t_ns);
    if (!(dt > 0.0)) continue;
    if (!(m.position.z() < first.position.z())) continue;  // darts fly toward the board
    const double distance = (m.position - first.position).norm();
    const double speed = distance / dt;
    if (speed < config_.init_speed_min || speed > config_.init_speed_max) continue;
    if (distance < best_distance) {
      best_distance = distance;
      best = static_cast<int>(i);
    }
  }
  return best;
}

void TrajectoryManager::initialise(Trajectory& tentative, const Measurement3d& second) const {
  const Measurement3d& first = tentative.first;
  const double dt = seconds(second.t_ns - first.t_ns);
  State6 x;
  x.head<3>() = second.position;
  // The chord's slope is the velocity at mid-interval; gravity has changed vy by -g·dt/2 since.
  x.tail<3>() = (second.position - first.position) / dt;
  x[4] -= 0.5 * kGravity * dt;
  const Eigen::Matrix3d& r1 = first.covariance;
  const Eigen::Matrix3d& r2 = second.covariance;
  Cov6 p;
  p.topLeftCorner<3, 3>() = r2;
  p.topRightCorner<3, 3>() = r2 / dt;
  p.bottomLeftCorner<3, 3>() = r2 / dt;
  // The chord also misses how the velocity wandered under the process noise during dt: the
  // end velocity differs from the mean one by (1/dt)∫(s-t1)a(s)ds, variance q·dt/3 per axis.
  p.bottomRightCorner<3, 3>() = (r1 + r2) / (dt * dt);
  p.bottomRightCorner<3, 3>().diagonal().array() += config_.accel_noise_q * dt / 3.0;
  const Cov6 symmetric = 0.5 * (p + p.transpose());
  tentative.filter = BallisticFilter(x, symmetric, second.t_ns, config_.accel_noise_q);
  tentative.initialised = true;
}

std::size_t TrajectoryManager::slot_for_new(std::int64_t step_ns) {
  if (count_ < kMaxTrajectories) return count_++;
  std::size_t best = kMaxTrajectories;
  for (std::size_t s = 0; s < count_; ++s) {
    const Trajectory& t = trajectories_[s];
    if (t.last_update_ns >= step_ns) continue;  // touched in this step: it has news
    if (best == kMaxTrajectories) {
      best = s;
      continue;
    }
    const Trajectory& b = trajectories_[best];
    // A false start must never block a real dart: tentative ones go first, then the stalest.
    const bool better = (!t.initialised && b.initialised) ||
                        (t.initialised == b.initialised && t.last_update_ns < b.last_update_ns);
    if (better) best = s;
  }
  return best;
}

std::span<const TrackPrediction> TrajectoryManager::process(std::int64_t step_ns,
                                                           std::span<const Measurement3d> measurements) {
  const std::size_t n = std::min(measurements.size(), kMaxMeasurementsPerStep);
  ignored_ += measurements.size() - n;

  age_out(step_ns);

  std::array<Measurement3d, kMaxMeasurementsPerStep> floored;
  const double floor2 = config_.measurement_floor_m * config_.measurement_floor_m;
  for (std::size_t i = 0; i < n; ++i) {
    floored[i] = measurements[i];
    floored[i].covariance.diagonal().array() += floor2;
  }
  const std::span<const Measurement3d> step_measurements(floored.data(), n);

  Taken took;
  took.fill(-1);
  std::array<bool, kMaxMeasurementsPerStep> free_measurement;
  free_measurement.fill(true);
  const std::size_t existing = count_;

  // Established trajectories first: several may take the same measurement (resolved below).
  for (std::size_t s = 0; s < existing; ++s) {
    Trajectory& t = trajectories_[s];
    if (!t.initialised) continue;
    const int best = nearest_in_gate(t.filter, step_measurements);
    if (best < 0) continue;
    const Measurement3d& m = step_measurements[best];
    t.filter.predict_to(m.t_ns);
    t.filter.update(m.position, m.covariance);
    ++t.measurements;
    t.last_update_ns = step_ns;
    took[s] = best;
    free_measurement[best] = false;
  }

  // Tentative trajectories see only what the established ones left; all see the same set.
  std::array<bool, kMaxMeasurementsPerStep> unclaimed = free_measurement;
  for (std::size_t s = 0; s < existing; ++s) {
    Trajectory& t = trajectories_[s];
    if (t.initialised) continue;
    const int best = nearest_second_point(t, step_measurements, {unclaimed.data(), n});
    if (best < 0) continue;
    initialise(t, step_measurements[best]);
    ++t.measurements;
    t.last_update_ns = step_ns;
    took[s] = best;
    free_measurement[best] = false;
  }

  // Whatever nobody took may be the first point of a new dart.
  for (std::size_t i = 0; i < n; ++i) {
    if (!free_measurement[i]) continue;
    const std::size_t slot = slot_for_new(step_ns);
    if (slot == kMaxTrajectories) break;
    start_tentative(step_ns, step_measurements[i], slot);
    took[slot] = -1;  // new, not updated: it has no velocity to predict with
  }

  // Two trajectories that took the same measurement follow the same dart: keep the one with
  // more evidence (tie: the older id).
  std::array<bool, kMaxTrajectories> drop{};
  for (std::size_t s = 0; s < count_; ++s) {
    const Trajectory& t = trajectories_[s];
    if (took[s] < 0 || !t.initialised) continue;
    for (std::size_t r = 0; r < count_ && !drop[s]; ++r) {
      const Trajectory& o = trajectories_[r];
      if (r == s || took[r] != took[s] || !o.initialised) continue;
      drop[s] = o.measurements > t.measurements || (o.measurements == t.measurements && o.id < t.id);
    }
  }

  std::array<bool, kMaxTrajectories> updated{};
  for (std::size_t s = 0; s < count_; ++s) updated[s] = took[s] >= 0;
  const std::size_t predictions = make_predictions(updated, drop);
  compact(drop);
  return {predictions_.data(), predictions};
}

void TrajectoryManager::start_tentative(std::int64_t step_ns, const Measurement3d& m, std::size_t slot) {
  Trajectory& t = trajectories_[slot];
  t.id = next_id_++;
  t.measurements = 1;
  t.initialised = false;
  t.first = m;
  State6 x = State6::Zero();
  x.head<3>() = m.position;
  Cov6 p = Cov6::Zero();
  p.topLeftCorner<3, 3>() = m.covariance;
  t.filter = BallisticFilter(x, p, m.t_ns, config_.accel_noise_q);
  t.last_update_ns = step_ns;
  t.floor_var = 0.0;
  t.hit_extra_var = 0.0;
  t.swing_started = false;
  ++started_;
}

std::size_t TrajectoryManager::make_predictions(const std::array<bool, kMaxTrajectories>& updated,
                                                const std::array<bool, kMaxTrajectories>& drop) {
  std::size_t predictions = 0;
  for (std::size_t s = 0; s < count_; ++s) {
    const Trajectory& t = trajectories_[s];
    if (drop[s] || !updated[s] || !t.initialised) continue;
    const auto hit = t.swing_started
                         ? t.swing.predict_hit(config_.tip_wobble_ratio, config_.com_to_tip_m, config_.min_approach_speed)
                         : predict_hit(t.filter.state(), t.filter.covariance(), t.filter.time_ns(), t.filter.q(),
                                       config_.min_approach_speed);
    if (!hit) continue;
    TrackPrediction& out = predictions_[predictions++];
    out = {t.id, t.measurements, *hit};
    out.hit.covariance.diagonal().array() += t.hit_extra_var;
    if (t.swing_started) {
      out.hit.covariance *= variance_factor(t);
      continue;  // the swing model's hit is the tip's already
    }
    const double speed = hit->velocity.norm();
    // The tip leads the tracked point along its path (the flight by tip_lead_m; the centre of
    // mass by com_to_tip_m).
    const double lead = config_.track_centre_of_mass ? config_.com_to_tip_m : config_.tip_lead_m;
    if (speed > 0.0) out.hit.t_impact_ns -= static_cast<std::int64_t>(std::llround(lead / speed * 1e9));
  }
  return predictions;
}

}  // namespace dartcatch::rt
