// TrajectoryManager's step with the swing model (tracker.model: per-camera-swing): the
// per-camera plane constraints of section 8, but each trajectory is a bank of filters whose
// state holds the flight's swing as a damped oscillation (swing_filter.hpp). docs/estimator.md,
// section 11.
#include <Eigen/Cholesky>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

#include "dartcatch/rt/estimator/trajectory_manager.hpp"
#include "learnt_variance.hpp"
#include "view_groups.hpp"

namespace dartcatch::rt {

namespace {
SwingBankConfig bank_config(const TrackerConfig& c) {
  SwingBankConfig b;
  b.hypotheses = c.swing_hypotheses;
  b.f_min_hz = c.swing_f_min_hz;
  b.f_max_hz = c.swing_f_max_hz;
  b.decay = c.swing_decay;
  b.q_path = c.swing_path_q;
  b.q_swing = c.swing_q;
  b.swing_sigma_m = c.swing_sigma_m;
  b.lever_m = c.com_to_flight_m;
  return b;
}

// The best hypothesis' path as the trajectory's ballistic summary (TrajectoryView, ageing).
BallisticFilter summary_of(const SwingBank& bank, double q) {
  const SwingFilter& f = bank.best();
  return BallisticFilter(f.state().head<6>(), f.covariance().topLeftCorner<6, 6>(), f.time_ns(), q);
}
}  // namespace

void TrajectoryManager::start_swing(Trajectory& t) const {
  // A start (section 8) is the flight centre's; the centre of mass is com_to_flight_m ahead
  // along its velocity (the swing prior covers the offset across it).
  const BallisticFilter& f = t.filter;
  State6 x = f.state();
  const double speed = x.tail<3>().norm();
  if (speed > 0.0) x.head<3>() += config_.com_to_flight_m / speed * x.tail<3>();
  t.swing.start(x, f.covariance(), f.time_ns(), bank_config(config_));
  t.swing_started = true;
  t.filter = summary_of(t.swing, config_.swing_path_q);
  t.hit_extra_var = 0.0;
  t.floor_var = config_.swing_floor_m * config_.swing_floor_m;
  t.nis_sum = 0.0;
  t.nis_dof = 0;
  t.swing_power = config_.swing_sigma_m * config_.swing_sigma_m;
  if (config_.swing_noise_per_power > 0.0) t.swing.set_swing_power(t.swing_power, config_.swing_noise_per_power);
}

double TrajectoryManager::variance_factor(const Trajectory& t) const {
  // The mean NIS per degree of freedom, shrunk toward 1 by swing_variance_prior_dof pseudo
  // degrees of freedom (an inverse-gamma prior on the factor): from n dof alone its sampling
  // variance is 2/n, and a chance small factor would make a short track overconfident.
  const double prior = config_.swing_variance_prior_dof;
  return std::clamp((t.nis_sum + prior) / (static_cast<double>(t.nis_dof) + prior), config_.swing_variance_factor_min,
                    config_.swing_variance_factor_max);
}

std::uint32_t TrajectoryManager::update_swing(Trajectory& t, std::span<const ViewMeasurement> views) const {
  std::uint32_t took = 0;
  for (std::size_t begin = 0; begin < views.size();) {
    const std::size_t end = camera_group_end(views, begin);
    const int best = nearest_in_group(views, begin, end, config_.view_gate_chi2, [&](const ViewMeasurement& m) {
      t.swing.predict_to(m.t_ns);  // a camera's views share their time: predicted once
      return t.swing.mahalanobis2(m.h, m.b, view_noise(m, t.filter.state().head<3>(), std::sqrt(t.floor_var)));
    });
    if (best >= 0) {
      const ViewMeasurement& m = views[static_cast<std::size_t>(best)];
      const Eigen::Vector3d p = t.filter.state().head<3>();
      // Covariance matching on the best hypothesis' innovation, as update_with_view: what the
      // swing model leaves unexplained becomes the trajectory's floor.
      t.swing.predict_to(m.t_ns);
      const SwingFilter& predicted = t.swing.best();
      const Eigen::Vector2d r = predicted.innovation(m.h, m.b);
      const Eigen::Matrix2d hph = predicted.predicted_covariance(m.h);
      const double sample = floor_sample(r, hph + view_noise(m, p, 0.0), m.h);
      const Eigen::Matrix2d noise = view_noise(m, p, std::sqrt(t.floor_var));
      if (t.measurements >= config_.floor_settle_steps) {
        t.nis_sum += r.dot((hph + noise).ldlt().solve(r));  // the innovation's NIS
        t.nis_dof += 2;
      }
      t.swing.update(m.h, m.b, noise);
      if (t.measurements >= config_.floor_settle_steps && config_.swing_floor_gain > 0.0) {
        t.floor_var = learnt_variance(t.floor_var, sample, config_.swing_floor_gain, config_.swing_floor_min_m,
                                      config_.floor_max_m);
      }
      t.filter = summary_of(t.swing, config_.swing_path_q);
      if (config_.swing_noise_per_power > 0.0) {
        const double g = config_.swing_power_gain;
        t.swing_power = (1.0 - g) * t.swing_power + g * t.swing.best().swing_power();
        t.swing.set_swing_power(t.swing_power, config_.swing_noise_per_power);
      }
      took |= std::uint32_t{1} << static_cast<unsigned>(best);
    }
    begin = end;
  }
  return took;
}

}  // namespace dartcatch::rt
