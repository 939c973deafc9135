#pragma once
// The flight's swing as a state (tracker.model: per-camera-swing; docs/estimator.md section 11).
// A wobbling dart's flight swings about its ballistic path: the axis tilts by
// θ(t) = A e^{−t/τ} sin(ωt + φ) in two directions across the flight, so the flight centre, a
// lever L behind the centre of mass, is displaced by −L θ. The swing is correlated from view to
// view (8–20 Hz at 50 fps is 2.5–6 views per period), which no white measurement noise
// describes. Here it is part of the state:
//     x = (p, v, s1, ṡ1, s2, ṡ2),  the ballistic centre of mass p, v (the views see the flight
// centre, lever_m behind it along the flight direction v/|v|: linearised in v) and the swing s1 e1 + s2 e2
// along two directions e1, e2 across the flight (swing_basis of the path's velocity, so they
// turn with the flight direction along the parabola, as the dart's axis does), each a damped
// oscillator s̈ = −(ω² + a²) s − 2a ṡ + w of known frequency ω and decay a (exact transition,
// white acceleration noise q_swing). The tip swings the other way, by the ratio of the levers,
// so the hit is the path's crossing minus ratio × the swing predicted to the crossing time.
// ω is unknown per throw: SwingBank runs one filter per frequency hypothesis and weighs them
// by their innovations' likelihood. Allocation-free.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <optional>

#include "dartcatch/rt/estimator/ballistic_filter.hpp"
#include "dartcatch/rt/estimator/hit_predictor.hpp"

namespace dartcatch::rt {

using State10 = Eigen::Matrix<double, 10, 1>;
using Cov10 = Eigen::Matrix<double, 10, 10>;

struct SwingModel {
  double omega = 2.0 * 3.141592653589793 * 12.0;  // rad/s
  double decay = 3.3;                              // a, 1/s
  double q_path = 0.002;                           // m²/s³, white acceleration noise of the path
  double q_swing = 0.5;                            // m²/s³, white acceleration noise of the swing
  // The tracked point (p, v) is the centre of mass; each view sees the flight centre this far
  // behind it along the flight direction (plus the swing). 0: the path is the flight's own.
  double lever_m = 0.0;
};

// Two unit directions across a flight with this velocity: e1 horizontal (v × y), e2 = d × e1.
struct SwingBasis {
  Eigen::Vector3d e1 = Eigen::Vector3d::UnitX();
  Eigen::Vector3d e2 = Eigen::Vector3d::UnitY();
};
SwingBasis swing_basis(const Eigen::Vector3d& velocity);

// The swing's 2×2 transition over h seconds (exact for any sign of h).
Eigen::Matrix2d swing_transition(double omega, double decay, double h);

class SwingFilter {
 public:
  SwingFilter() = default;
  SwingFilter(const State10& x, const Cov10& p, std::int64_t t_ns, const SwingModel& model);

  void predict_to(std::int64_t t_ns);
  // One camera's plane pair 0 = h (p + swing) + b + e, e ~ N(0, r): the innovation's squared
  // Mahalanobis distance and log-likelihood, and the update.
  double mahalanobis2(const Eigen::Matrix<double, 2, 3>& h, const Eigen::Vector2d& b, const Eigen::Matrix2d& r) const;
  void update(const Eigen::Matrix<double, 2, 3>& h, const Eigen::Vector2d& b, const Eigen::Matrix2d& r);
  // The update, returning the innovation's log-likelihood before it.
  double update_with_likelihood(const Eigen::Matrix<double, 2, 3>& h, const Eigen::Vector2d& b,
                                const Eigen::Matrix2d& r);
  // The innovation −(H x + b) and its covariance without measurement noise, H P Hᵀ.
  Eigen::Vector2d innovation(const Eigen::Matrix<double, 2, 3>& h, const Eigen::Vector2d& b) const;
  Eigen::Matrix2d predicted_covariance(const Eigen::Matrix<double, 2, 3>& h) const;

  // Where and when the tip, tip_lead_m ahead of the centre of mass along the flight and swinging
  // by −tip_ratio × the flight's swing, crosses z = 0, with the covariance; nullopt when the
  // path does not approach the board.
  std::optional<HitPrediction> predict_hit(double tip_ratio, double tip_lead_m, double min_approach_speed) const;

  Eigen::Vector3d swing() const;
  // Where the views see the dart: the centre of mass lever_m behind along v, plus the swing.
  Eigen::Vector3d flight_centre() const;
  // The swing's estimated mean square per direction.
  double swing_power() const;
  void set_swing_noise(double q_swing) { model_.q_swing = q_swing; }
  double omega() const { return model_.omega; }
  const State10& state() const { return x_; }
  const Cov10& covariance() const { return p_; }
  std::int64_t time_ns() const { return t_ns_; }

 private:
  Eigen::Matrix<double, 2, 10> observation(const Eigen::Matrix<double, 2, 3>& h) const;
  void relinearise();
  Cov10 noise(double h) const;

  State10 x_ = State10::Zero();
  Cov10 p_ = Cov10::Identity();
  std::int64_t t_ns_ = 0;
  SwingModel model_{};
  SwingBasis basis_{};                                         // at the predicted state
  Eigen::Matrix3d lever_jacobian_ = Eigen::Matrix3d::Zero();   // ∂(−L v/|v|)/∂v there
};

inline constexpr std::size_t kMaxSwingHypotheses = 16;

struct SwingBankConfig {
  int hypotheses = 7;            // frequencies spread evenly over [f_min, f_max]
  double f_min_hz = 8.0;
  double f_max_hz = 20.0;
  double decay = 3.3;            // 1/s
  double q_path = 0.002;
  double q_swing = 0.5;
  double swing_sigma_m = 0.02;   // the swing's prior sigma per direction at the start
  double lever_m = 0.0;          // SwingModel::lever_m
  double weight_floor = 1e-6;    // no hypothesis' weight drops below this (it may come back)
};

// One SwingFilter per frequency, weighted by how well each predicted the views.
class SwingBank {
 public:
  SwingBank() = default;
  // From a ballistic start of the centre of mass (x, p at t_ns): the swing starts at zero with
  // swing_sigma_m.
  void start(const State6& x, const Cov6& p, std::int64_t t_ns, const SwingBankConfig& config);

  // Every hypothesis to t_ns (views are applied in time order; a rejected view's prediction is
  // kept, which is the same estimate at a later time).
  void predict_to(std::int64_t t_ns);
  // The smallest squared Mahalanobis distance of a view over the hypotheses, at their time.
  double mahalanobis2(const Eigen::Matrix<double, 2, 3>& h, const Eigen::Vector2d& b, const Eigen::Matrix2d& r) const;
  // Every hypothesis takes the view; the weights follow the likelihoods.
  void update(const Eigen::Matrix<double, 2, 3>& h, const Eigen::Vector2d& b, const Eigen::Matrix2d& r);

  // The weighted mixture of the hypotheses' hits (mean, and covariance with their spread).
  std::optional<HitPrediction> predict_hit(double tip_ratio, double tip_lead_m, double min_approach_speed) const;
  // The most probable hypothesis' path as a ballistic state (for the trajectory's summary).
  const SwingFilter& best() const;
  // Each hypothesis' swing noise from the swing's power (m² per direction):
  // q = noise_per_power · ω³ · power, so the model's slack grows with the swing it follows.
  void set_swing_power(double power, double noise_per_power);
  double weight(std::size_t i) const { return weights_[i]; }
  std::size_t size() const { return n_; }

 private:
  std::array<SwingFilter, kMaxSwingHypotheses> filters_{};
  std::array<double, kMaxSwingHypotheses> weights_{};
  std::size_t n_ = 0;
  double weight_floor_ = 0.0;
};

}  // namespace dartcatch::rt
