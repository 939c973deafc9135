// TrajectoryManager's step with the per-camera measurement model (Approach 2): each camera's
// detection updates a trajectory on its own, through its two plane constraints, at that
// camera's exposure time. docs/estimator.md, section 8.
#include <algorithm>
#include <cmath>
#include <cstdint>

#include "dartcatch/rt/estimator/trajectory_manager.hpp"
#include "dartcatch/rt/estimator/view_initialiser.hpp"
#include "learnt_variance.hpp"
#include "view_groups.hpp"

namespace dartcatch::rt {

namespace {
// One bit per view of the step: which views a trajectory took.
using ViewBits = std::uint32_t;
static_assert(kMaxViewsPerStep <= 32, "ViewBits holds one bit per view");

ViewBits bit(int view) { return ViewBits{1} << static_cast<unsigned>(view); }
}  // namespace

int TrajectoryManager::nearest_view_in_gate(const BallisticFilter& filter, double floor_m,
                                            std::span<const ViewMeasurement> group) const {
  int best = -1;
  double best_d2 = config_.view_gate_chi2;
  for (std::size_t i = 0; i < group.size(); ++i) {
    BallisticFilter predicted = filter;
    predicted.predict_to(group[i].t_ns);
    const Eigen::Vector3d p = predicted.state().head<3>();
    const double d2 =
        predicted.mahalanobis2(group[i].h, group[i].b, view_noise(group[i], p, floor_m));
    if (d2 < best_d2) {
      best_d2 = d2;
      best = static_cast<int>(i);
    }
  }
  return best;
}

void TrajectoryManager::update_with_view(Trajectory& t, const ViewMeasurement& m) const {
  t.filter.predict_to(m.t_ns);
  const Eigen::Vector3d p = t.filter.state().head<3>();
  // Covariance matching on the innovation r: E[r rᵀ] = h P hᵀ + pixel noise + floor²·h hᵀ.
  const Eigen::Vector2d r = view_residual(m, p);
  const Eigen::Matrix2d predicted = m.h * t.filter.covariance().topLeftCorner<3, 3>() * m.h.transpose() +
                                    view_noise(m, p, 0.0);
  const double sample = floor_sample(r, predicted, m.h);
  t.filter.update(m.h, m.b, view_noise(m, p, std::sqrt(t.floor_var)));
  if (t.measurements < config_.floor_settle_steps) return;
  t.floor_var = learnt_variance(t.floor_var, sample, config_.floor_adapt_gain, config_.floor_min_m, config_.floor_max_m);
  t.hit_extra_var = config_.tip_wobble_ratio * config_.tip_wobble_ratio * t.floor_var;
}

namespace {
// At most one view per camera per step (kMaxViewsPerStep views, so at most that many cameras).
constexpr std::size_t kMaxStepViews = kMaxViewsPerStep;

Eigen::Vector3d direction_of(const BallisticFilter& f) {
  const Eigen::Vector3d v = f.state().tail<3>();
  const double n = v.norm();
  return n > 0.0 ? Eigen::Vector3d(v / n) : Eigen::Vector3d(0.0, 0.0, -1.0);
}
}  // namespace

std::uint32_t TrajectoryManager::update_centre_of_mass(Trajectory& t, std::span<const ViewMeasurement> views) const {
  const double lever = config_.com_to_flight_m;
  const double floor_m = std::sqrt(t.floor_var);
  const double prior_var = t.wobble_var;
  // 1. One view per camera, gated where the flight centre is if the axis is the flight
  //    direction, with the prior's spread of the axis as extra noise.
  std::array<int, kMaxStepViews> chosen{};
  std::size_t n_chosen = 0;
  for (std::size_t begin = 0; begin < views.size();) {
    const std::size_t end = camera_group_end(views, begin);
    const int best = nearest_in_group(views, begin, end, config_.view_gate_chi2, [&](const ViewMeasurement& m) {
      BallisticFilter predicted = t.filter;
      predicted.predict_to(m.t_ns);
      const Eigen::Vector3d d = direction_of(predicted);
      const Eigen::Vector3d flight = predicted.state().head<3>() - lever * d;
      const Eigen::Matrix3d spread = prior_var * (Eigen::Matrix3d::Identity() - d * d.transpose());
      const Eigen::Matrix2d noise = view_noise(m, flight, floor_m) + lever * lever * m.h * spread * m.h.transpose();
      return predicted.mahalanobis2(m.h, m.b - lever * (m.h * d), noise);
    });
    if (best >= 0 && n_chosen < chosen.size()) chosen[n_chosen++] = best;
    begin = end;
  }
  if (n_chosen == 0) return 0;

  // 2. The step's axis: the chosen views' image planes and the prior about the flight direction.
  std::array<AxisView, kMaxStepViews> axis_views{};
  std::size_t n_axis = 0;
  for (std::size_t k = 0; k < n_chosen; ++k) {
    const ViewMeasurement& m = views[static_cast<std::size_t>(chosen[k])];
    if (m.has_axis) axis_views[n_axis++] = m.axis;
  }
  const Eigen::Vector3d d = direction_of(t.filter);
  Eigen::Vector3d axis = d;
  Eigen::Matrix3d axis_cov = prior_var * (Eigen::Matrix3d::Identity() - d * d.transpose());
  if (const auto e = estimate_axis({axis_views.data(), n_axis}, d, std::sqrt(prior_var))) {
    axis = e->axis;
    axis_cov = e->covariance;
  }

  // 3. The updates, each camera at its own time. The axis' error is common to the step's views;
  //    sequential updates would count it as independent in each, so each view carries it
  //    n_chosen times (conservative; right where the axis error dominates the views' own noise).
  const double shared = static_cast<double>(n_chosen);
  std::uint32_t took = 0;
  for (std::size_t k = 0; k < n_chosen; ++k) {
    const ViewMeasurement& m = views[static_cast<std::size_t>(chosen[k])];
    t.filter.predict_to(m.t_ns);
    const Eigen::Vector3d com = t.filter.state().head<3>();
    const Eigen::Vector3d flight = com - lever * axis;
    const Eigen::Vector2d b = m.b - lever * (m.h * axis);
    const Eigen::Matrix2d axis_noise = shared * lever * lever * m.h * axis_cov * m.h.transpose();
    const Eigen::Vector2d r = m.h * com + b;
    const Eigen::Matrix2d predicted = m.h * t.filter.covariance().topLeftCorner<3, 3>() * m.h.transpose() +
                                      view_noise(m, flight, 0.0) + axis_noise;
    const double sample = floor_sample(r, predicted, m.h);
    t.filter.update(m.h, b, view_noise(m, flight, floor_m) + axis_noise);
    took |= bit(chosen[k]);
    if (t.measurements < config_.floor_settle_steps) continue;
    t.floor_var = learnt_variance(t.floor_var, sample, config_.floor_adapt_gain, config_.floor_min_m, config_.floor_max_m);
  }

  // 4. The wobble: the posterior mean square of the axis' deviation from the flight direction
  //    per transverse axis, E[|δ|²] = |δ̂|² + tr Σ, halved (EM for the prior's variance).
  if (n_axis > 0) {
    const Eigen::Vector3d deviation = axis - axis.dot(d) * d;
    const double sample = 0.5 * (deviation.squaredNorm() + axis_cov.trace());
    t.wobble_var = learnt_variance(t.wobble_var, sample, config_.wobble_adapt_gain, config_.axis_prior_min_rad,
                                   config_.axis_prior_max_rad);
  }
  // The tip, com_to_tip_m ahead of the centre of mass, swings about its path by that lever times
  // the axis' deviation at impact: averaged out, with the learnt wobble as its variance.
  t.hit_extra_var = config_.com_to_tip_m * config_.com_to_tip_m * t.wobble_var;
  return took;
}

void TrajectoryManager::move_start_to_centre_of_mass(Trajectory& t) const {
  // A start is the flight centre's state; the centre of mass is com_to_flight_m ahead along the
  // axis, taken as the flight direction with the prior's spread.
  const BallisticFilter& f = t.filter;
  const Eigen::Vector3d d = direction_of(f);
  State6 x = f.state();
  x.head<3>() += config_.com_to_flight_m * d;
  Cov6 p = f.covariance();
  p.topLeftCorner<3, 3>() += config_.com_to_flight_m * config_.com_to_flight_m * t.wobble_var *
                             (Eigen::Matrix3d::Identity() - d * d.transpose());
  t.filter = BallisticFilter(x, p, f.time_ns(), f.q());
}

void TrajectoryManager::initialise_from_seed(Trajectory& tentative, const SeedPoint& second,
                                             std::span<const ViewMeasurement> views) const {
  const std::array<ViewMeasurement, 4> four = {tentative.first_views[0], tentative.first_views[1],
                                               views[static_cast<std::size_t>(second.view_a)],
                                               views[static_cast<std::size_t>(second.view_b)]};
  const auto start =
      initialise_from_views(four, second.point.t_ns, config_.measurement_floor_m, config_.view_accel_noise_q);
  if (!start) {
    initialise(tentative, second.point);
    const BallisticFilter& f = tentative.filter;
    tentative.filter = BallisticFilter(f.state(), f.covariance(), f.time_ns(), config_.view_accel_noise_q);
    return;
  }
  tentative.filter = BallisticFilter(start->x, start->p, start->t_ns, config_.view_accel_noise_q);
  tentative.initialised = true;
}

namespace {
void start_floor(double floor_m, double ratio, double& floor_var, double& hit_extra_var) {
  floor_var = floor_m * floor_m;
  hit_extra_var = ratio * ratio * floor_var;
}
}  // namespace

std::span<const TrackPrediction> TrajectoryManager::process_views(std::int64_t step_ns,
                                                                 std::span<const ViewMeasurement> all_views,
                                                                 std::span<const SeedPoint> all_seeds) {
  const std::size_t n_views = std::min(all_views.size(), kMaxViewsPerStep);
  const std::size_t n_seeds = std::min(all_seeds.size(), kMaxMeasurementsPerStep);
  ignored_ += (all_views.size() - n_views) + (all_seeds.size() - n_seeds);
  const std::span<const ViewMeasurement> views = all_views.first(n_views);

  age_out(step_ns);

  // Seeds that refer to an ignored view cannot be used.
  std::array<SeedPoint, kMaxMeasurementsPerStep> seeds;
  std::array<Measurement3d, kMaxMeasurementsPerStep> seed_points;
  std::size_t seed_count = 0;
  const double floor2 = config_.measurement_floor_m * config_.measurement_floor_m;
  for (std::size_t i = 0; i < n_seeds; ++i) {
    const SeedPoint& s = all_seeds[i];
    if (s.view_a < 0 || s.view_b < 0 || static_cast<std::size_t>(s.view_a) >= n_views ||
        static_cast<std::size_t>(s.view_b) >= n_views) {
      ++ignored_;
      continue;
    }
    seeds[seed_count] = s;
    seeds[seed_count].point.covariance.diagonal().array() += floor2;
    seed_points[seed_count] = seeds[seed_count].point;
    ++seed_count;
  }

  std::array<ViewBits, kMaxTrajectories> took{};
  ViewBits taken = 0;
  const std::size_t existing = count_;

  // Established trajectories: one view per camera at most, camera by camera in the given order,
  // each at its own time. Several trajectories may take the same view (resolved below).
  for (std::size_t s = 0; s < existing; ++s) {
    Trajectory& t = trajectories_[s];
    if (!t.initialised) continue;
    if (config_.track_centre_of_mass || t.swing_started) {
      took[s] = t.swing_started ? update_swing(t, views) : update_centre_of_mass(t, views);
      if (took[s] != 0) {
        ++t.measurements;
        t.last_update_ns = step_ns;
        taken |= took[s];
      }
      continue;
    }
    for (std::size_t begin = 0; begin < n_views;) {
      const std::size_t end = camera_group_end(views, begin);
      const int local = nearest_view_in_gate(t.filter, std::sqrt(t.floor_var), views.subspan(begin, end - begin));
      if (local >= 0) {
        const int index = static_cast<int>(begin) + local;
        update_with_view(t, views[static_cast<std::size_t>(index)]);
        took[s] |= bit(index);
      }
      begin = end;
    }
    if (took[s] != 0) {
      ++t.measurements;
      t.last_update_ns = step_ns;
      taken |= took[s];
      // Swing model: the swing is not observable from a trajectory's first few views, so it
      // starts as the per-camera model and becomes a bank once it has enough measurements and
      // its velocity is known well enough for the bank's linearisation (flight direction).
      if (config_.track_swing && !t.swing_started && t.measurements >= config_.swing_start_measurements &&
          t.filter.covariance().bottomRightCorner<3, 3>().trace() <=
              3.0 * config_.swing_start_velocity_sigma * config_.swing_start_velocity_sigma) {
        start_swing(t);
      }
    }
  }

  // Tentative trajectories see the seeds whose views the established ones left.
  std::array<bool, kMaxMeasurementsPerStep> offered{};
  for (std::size_t i = 0; i < seed_count; ++i) offered[i] = ((bit(seeds[i].view_a) | bit(seeds[i].view_b)) & taken) == 0;
  for (std::size_t s = 0; s < existing; ++s) {
    Trajectory& t = trajectories_[s];
    if (t.initialised) continue;
    const int best = nearest_second_point(t, {seed_points.data(), seed_count}, {offered.data(), seed_count});
    if (best < 0) continue;
    const SeedPoint& seed = seeds[static_cast<std::size_t>(best)];
    initialise_from_seed(t, seed, views);
    start_floor(config_.measurement_floor_m, config_.tip_wobble_ratio, t.floor_var, t.hit_extra_var);
    t.swing_started = false;
    if (config_.track_centre_of_mass) {
      t.wobble_var = config_.axis_prior_rad * config_.axis_prior_rad;
      t.hit_extra_var = config_.com_to_tip_m * config_.com_to_tip_m * t.wobble_var;
      if (t.initialised) move_start_to_centre_of_mass(t);
    }
    ++t.measurements;
    t.last_update_ns = step_ns;
    took[s] = bit(seed.view_a) | bit(seed.view_b);
  }
  for (std::size_t s = 0; s < existing; ++s) {
    if (!trajectories_[s].initialised || took[s] == 0) continue;
    taken |= took[s];
  }

  // A seed none of whose views was taken may be the first point of a new dart.
  for (std::size_t i = 0; i < seed_count; ++i) {
    const SeedPoint& seed = seeds[i];
    if (((bit(seed.view_a) | bit(seed.view_b)) & taken) != 0) continue;
    const std::size_t slot = slot_for_new(step_ns);
    if (slot == kMaxTrajectories) break;
    start_tentative(step_ns, seed.point, slot);
    Trajectory& t = trajectories_[slot];
    t.first_views = {views[static_cast<std::size_t>(seed.view_a)], views[static_cast<std::size_t>(seed.view_b)]};
    start_floor(config_.measurement_floor_m, config_.tip_wobble_ratio, t.floor_var, t.hit_extra_var);
    took[slot] = 0;  // new, not updated: it has no velocity to predict with
  }

  // Two trajectories that took a common view follow the same dart: keep the one with more
  // evidence (tie: the older id).
  std::array<bool, kMaxTrajectories> drop{};
  for (std::size_t s = 0; s < count_; ++s) {
    const Trajectory& t = trajectories_[s];
    if (took[s] == 0 || !t.initialised) continue;
    for (std::size_t r = 0; r < count_ && !drop[s]; ++r) {
      const Trajectory& o = trajectories_[r];
      if (r == s || (took[r] & took[s]) == 0 || !o.initialised) continue;
      drop[s] = o.measurements > t.measurements || (o.measurements == t.measurements && o.id < t.id);
    }
  }

  std::array<bool, kMaxTrajectories> updated{};
  for (std::size_t s = 0; s < count_; ++s) updated[s] = took[s] != 0;
  const std::size_t predictions = make_predictions(updated, drop);
  compact(drop);
  return {predictions_.data(), predictions};
}

}  // namespace dartcatch::rt
