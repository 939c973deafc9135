#include "dartcatch/rt/estimator/ballistic_filter.hpp"

#include <Eigen/Dense>
#include <cmath>

namespace dartcatch::rt {

namespace {
double seconds_between(std::int64_t from_ns, std::int64_t to_ns) {
  return static_cast<double>(to_ns - from_ns) * 1e-9;
}
}  // namespace

Eigen::Matrix<double, 6, 6> transition_matrix(double h) {
  Eigen::Matrix<double, 6, 6> phi = Eigen::Matrix<double, 6, 6>::Identity();
  phi.topRightCorner<3, 3>() = h * Eigen::Matrix3d::Identity();
  return phi;
}

State6 gravity_input(double h) {
  // Exact kinematics, so it holds for negative h too.
  State6 g = State6::Zero();
  g[1] = -0.5 * kGravity * h * h;
  g[4] = -kGravity * h;
  return g;
}

Cov6 process_noise(double h, double q) {
  // Continuous white acceleration noise integrated over the step. For h < 0 (predicting
  // backwards) the noise accumulated over |h| is mapped back through Φ(h); that gives the same
  // blocks with |h|³ and |h| on the diagonal and h|h| off it, so uncertainty grows either way.
  const double a = std::abs(h);
  const double pp = a * a * a / 3.0 * q;
  const double pv = h * a / 2.0 * q;
  const double vv = a * q;
  Cov6 noise = Cov6::Zero();
  noise.topLeftCorner<3, 3>().diagonal().setConstant(pp);
  noise.topRightCorner<3, 3>().diagonal().setConstant(pv);
  noise.bottomLeftCorner<3, 3>().diagonal().setConstant(pv);
  noise.bottomRightCorner<3, 3>().diagonal().setConstant(vv);
  return noise;
}

BallisticFilter::BallisticFilter(const State6& x, const Cov6& p, std::int64_t t_ns, double q)
    : x_(x), p_(p), t_ns_(t_ns), q_(q) {}

void BallisticFilter::predict_to(std::int64_t t_ns) {
  if (t_ns == t_ns_) return;
  const double h = seconds_between(t_ns_, t_ns);
  const Eigen::Matrix<double, 6, 6> phi = transition_matrix(h);
  x_ = phi * x_ + gravity_input(h);
  const Cov6 p = phi * p_ * phi.transpose() + process_noise(h, q_);
  p_ = 0.5 * (p + p.transpose());
  t_ns_ = t_ns;
}

double BallisticFilter::mahalanobis2(const Eigen::Vector3d& z, const Eigen::Matrix3d& r) const {
  const Eigen::Vector3d innovation = z - x_.head<3>();
  const Eigen::Matrix3d s = p_.topLeftCorner<3, 3>() + r;
  return innovation.dot(s.ldlt().solve(innovation));
}

void BallisticFilter::update(const Eigen::Vector3d& z, const Eigen::Matrix3d& r) {
  const Eigen::Vector3d innovation = z - x_.head<3>();
  const Eigen::Matrix3d s = p_.topLeftCorner<3, 3>() + r;
  // K = P Cᵀ S⁻¹, with C = [I 0] so P Cᵀ is the left three columns; S is symmetric.
  const Eigen::Matrix<double, 6, 3> pct = p_.leftCols<3>();
  const Eigen::Matrix<double, 6, 3> gain = s.ldlt().solve(pct.transpose()).transpose();
  x_ += gain * innovation;
  // Joseph form: stays positive semi-definite even with a gain that rounding made suboptimal.
  Eigen::Matrix<double, 6, 6> i_kc = Eigen::Matrix<double, 6, 6>::Identity();
  i_kc.leftCols<3>() -= gain;
  const Cov6 p = i_kc * p_ * i_kc.transpose() + gain * r * gain.transpose();
  p_ = 0.5 * (p + p.transpose());
}

double BallisticFilter::mahalanobis2(const Eigen::Matrix<double, 2, 3>& h, const Eigen::Vector2d& b,
                                     const Eigen::Matrix2d& r) const {
  const Eigen::Vector2d innovation = -(h * x_.head<3>() + b);
  const Eigen::Matrix2d s = h * p_.topLeftCorner<3, 3>() * h.transpose() + r;
  return innovation.dot(s.ldlt().solve(innovation));
}

void BallisticFilter::update(const Eigen::Matrix<double, 2, 3>& h, const Eigen::Vector2d& b,
                             const Eigen::Matrix2d& r) {
  const Eigen::Vector2d innovation = -(h * x_.head<3>() + b);
  // H = [h 0]: P Hᵀ = (left three columns of P) hᵀ.
  const Eigen::Matrix<double, 6, 2> pht = p_.leftCols<3>() * h.transpose();
  const Eigen::Matrix2d s = h * pht.topRows<3>() + r;
  const Eigen::Matrix<double, 6, 2> gain = s.ldlt().solve(pht.transpose()).transpose();
  x_ += gain * innovation;
  Eigen::Matrix<double, 6, 6> i_kh = Eigen::Matrix<double, 6, 6>::Identity();
  i_kh.leftCols<3>() -= gain * h;
  const Cov6 p = i_kh * p_ * i_kh.transpose() + gain * r * gain.transpose();
  p_ = 0.5 * (p + p.transpose());
}

}  // namespace dartcatch::rt
