#pragma once
// The paper's 6-state particle model with gravity: x = (x y z vx vy vz),
// x(k+1) = Φ(h) x(k) + Γ(h) u + v, with h the true time between measurements (from trigger
// timestamps, so a missed frame gives a longer step, not a wrong one). Process noise is white
// acceleration noise of spectral density q (m²/s³) on each axis. Allocation-free.
#include <Eigen/Core>
#include <cstdint>

namespace dartcatch::rt {

using State6 = Eigen::Matrix<double, 6, 1>;
using Cov6 = Eigen::Matrix<double, 6, 6>;

inline constexpr double kGravity = 9.81;
// chi-square 3 dof, 99.9 %: a 3D innovation beyond this is an outlier.
inline constexpr double kGateChi2Dof3 = 16.266;
// chi-square 2 dof, 99.9 %: the same for one camera's two plane constraints.
inline constexpr double kGateChi2Dof2 = 13.816;

Eigen::Matrix<double, 6, 6> transition_matrix(double h);
State6 gravity_input(double h);  // Γ(h) u with u = 1
Cov6 process_noise(double h, double q);

class BallisticFilter {
 public:
  BallisticFilter() = default;
  BallisticFilter(const State6& x, const Cov6& p, std::int64_t t_ns, double q);

  // Moves the estimate to time t_ns (forward or backward) without a measurement.
  void predict_to(std::int64_t t_ns);
  // Squared Mahalanobis distance of a position measurement z with covariance r at the
  // filter's current time (call predict_to first).
  double mahalanobis2(const Eigen::Vector3d& z, const Eigen::Matrix3d& r) const;
  void update(const Eigen::Vector3d& z, const Eigen::Matrix3d& r);

  // Two rows linear in the position (Approach 2's plane pair of one camera): 0 = h p + b + e,
  // e ~ N(0, r). Squared Mahalanobis distance of the innovation −(h p̂ + b), and the update.
  double mahalanobis2(const Eigen::Matrix<double, 2, 3>& h, const Eigen::Vector2d& b,
                      const Eigen::Matrix2d& r) const;
  void update(const Eigen::Matrix<double, 2, 3>& h, const Eigen::Vector2d& b, const Eigen::Matrix2d& r);

  const State6& state() const { return x_; }
  const Cov6& covariance() const { return p_; }
  std::int64_t time_ns() const { return t_ns_; }
  double q() const { return q_; }

 private:
  State6 x_ = State6::Zero();
  Cov6 p_ = Cov6::Identity();
  std::int64_t t_ns_ = 0;
  double q_ = 0.0;
};

}  // namespace dartcatch::rt
