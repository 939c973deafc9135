#include "dartcatch/rt/estimator/view_initialiser.hpp"

#include <Eigen/Dense>
#include <algorithm>

namespace dartcatch::rt {

namespace {
using Rows = Eigen::Matrix<double, 2, 6>;

double seconds(std::int64_t ns) { return static_cast<double>(ns) * 1e-9; }

Eigen::Vector3d gravity_offset(double dt) { return {0.0, -0.5 * kGravity * dt * dt, 0.0}; }

// The view's rows A (two rows in the state at t_ref) and right-hand side y: A x = y.
void rows_of(const ViewMeasurement& m, double dt, Rows& a, Eigen::Vector2d& y) {
  a.leftCols<3>() = m.h;
  a.rightCols<3>() = dt * m.h;
  y = -m.b - m.h * gravity_offset(dt);
}

Eigen::Vector3d position_at(const State6& x, double dt) { return x.head<3>() + dt * x.tail<3>() + gravity_offset(dt); }

// Inverse of the (symmetric) normal matrix; false when it is singular to rounding.
bool invert(const Cov6& normal, Cov6& inverse) {
  const Eigen::SelfAdjointEigenSolver<Cov6> eig(normal);
  if (eig.info() != Eigen::Success) return false;
  const double largest = eig.eigenvalues().maxCoeff();
  if (!(eig.eigenvalues().minCoeff() > 1e-13 * largest)) return false;
  inverse = eig.eigenvectors() * eig.eigenvalues().cwiseInverse().asDiagonal() * eig.eigenvectors().transpose();
  return true;
}
}  // namespace

std::optional<InitialState> initialise_from_views(std::span<const ViewMeasurement> views, std::int64_t t_ref_ns,
                                                  double floor_m, double q) {
  if (views.size() < 3) return std::nullopt;
  std::int64_t first = views[0].t_ns, last = views[0].t_ns;
  for (const ViewMeasurement& m : views) {
    first = std::min(first, m.t_ns);
    last = std::max(last, m.t_ns);
  }
  // One trigger's exposures (µs apart) do not determine a velocity, whatever the rank says.
  if (last - first < kMinViewSpanNs) return std::nullopt;
  // The velocity columns are scaled by the span, so position and velocity*span have comparable
  // columns: the normal matrix's condition then reflects the geometry, not the units.
  const double span = seconds(last - first);
  State6 scale = State6::Ones();
  scale.tail<3>().setConstant(1.0 / span);
  State6 x = State6::Zero();
  Cov6 inverse = Cov6::Zero();
  for (int pass = 0; pass < 2; ++pass) {
    Cov6 normal = Cov6::Zero();
    State6 rhs = State6::Zero();
    for (const ViewMeasurement& m : views) {
      const double dt = seconds(m.t_ns - t_ref_ns);
      Rows a;
      Eigen::Vector2d y;
      rows_of(m, dt, a, y);
      a = a * scale.asDiagonal();
      const Eigen::Matrix2d noise = pass == 0 ? m.normalised_cov : view_noise(m, position_at(x, dt), floor_m);
      const Eigen::Matrix2d w = noise.inverse();
      normal += a.transpose() * w * a;
      rhs += a.transpose() * w * y;
    }
    if (!invert(normal, inverse)) return std::nullopt;
    x = scale.cwiseProduct(inverse * rhs);
    for (const ViewMeasurement& m : views) {
      const double dt = seconds(m.t_ns - t_ref_ns);
      if (!(m.depth_row.dot(position_at(x, dt)) + m.depth_offset > 0.0)) return std::nullopt;
    }
  }
  InitialState out;
  out.x = x;
  // The second pass's normal matrix is the information of the scaled state: its inverse,
  // scaled back, is the covariance of x.
  Cov6 p = scale.asDiagonal() * inverse * scale.asDiagonal();
  p.bottomRightCorner<3, 3>().diagonal().array() += q * seconds(last - first) / 3.0;
  out.p = 0.5 * (p + p.transpose());
  out.t_ns = t_ref_ns;
  return out;
}

}  // namespace dartcatch::rt
