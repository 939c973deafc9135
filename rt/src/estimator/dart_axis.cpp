#include "dartcatch/rt/estimator/dart_axis.hpp"

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

namespace dartcatch::rt {

namespace {
// Step along the image axis (px) for the viewline's rate of turn: central differences of the
// undistortion, whose error is O(step²) (the lens' curvature) and ~1e-12 / step from its own
// accuracy, both far below any image angle's sigma.
constexpr double kStepPx = 0.5;
// Angle step for the plane's rate of turn (rad).
constexpr double kAngleStep = 1e-4;
// A residual's sensitivity to the image angle is kept at least this fraction of the plane's
// rate: when the axis runs along the viewline the image angle says nothing, but its sigma is
// then large too (a round blob), and a zero would give the view infinite weight.
constexpr double kMinSensitivity = 0.05;

Eigen::Vector3d ray_of(const Eigen::Vector2d& n) { return Eigen::Vector3d(n.x(), n.y(), 1.0); }

// The plane through the camera centre that contains the viewline of `pixel` and its rate of
// turn along the image direction `angle`: the 3D line whose image is tangent to that direction
// at `pixel` lies in it exactly (its rays span the viewline and the line's direction), however
// the lens bends its image.
std::optional<Eigen::Vector3d> plane_normal(const CameraModel& model, const Eigen::Vector2d& pixel, double angle) {
  const Eigen::Vector2d step = kStepPx * Eigen::Vector2d(std::cos(angle), std::sin(angle));
  const Eigen::Vector2d centre = model.pixel_to_normalised(pixel);
  const Eigen::Vector2d a = model.pixel_to_normalised(pixel + step);
  const Eigen::Vector2d b = model.pixel_to_normalised(pixel - step);
  if (!centre.allFinite() || !a.allFinite() || !b.allFinite()) return std::nullopt;
  const Eigen::Vector3d in_camera = ray_of(centre).cross(ray_of(a) - ray_of(b));
  const double norm = in_camera.norm();
  if (!(norm > 1e-15)) return std::nullopt;
  return model.calibration().rotation.transpose() * (in_camera / norm);
}

Eigen::Matrix3d information(std::span<const AxisView> views, const Eigen::Vector3d& at, const Eigen::Vector3d& d,
                            double prior_sigma) {
  Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
  for (const AxisView& v : views) {
    const double rate = v.normal_rate.norm();
    const double sensitivity = std::max(std::abs(v.normal_rate.dot(at)), kMinSensitivity * rate);
    const double variance = sensitivity * sensitivity * v.angle_sigma * v.angle_sigma;
    if (!(variance > 0.0)) continue;
    m += v.normal * v.normal.transpose() / variance;
  }
  if (prior_sigma > 0.0) m += (Eigen::Matrix3d::Identity() - d * d.transpose()) / (prior_sigma * prior_sigma);
  return m;
}
}  // namespace

std::optional<AxisView> make_axis_view(const CameraModel& model, int camera, const Eigen::Vector2d& pixel,
                                       double angle, double angle_sigma) {
  if (!std::isfinite(angle_sigma) || !(angle_sigma > 0.0) || !std::isfinite(angle)) return std::nullopt;
  const auto n = plane_normal(model, pixel, angle);
  const auto plus = plane_normal(model, pixel, angle + kAngleStep);
  const auto minus = plane_normal(model, pixel, angle - kAngleStep);
  if (!n || !plus || !minus) return std::nullopt;
  AxisView v;
  v.normal = *n;
  v.normal_rate = (*plus - *minus) / (2.0 * kAngleStep);
  v.angle_sigma = angle_sigma;
  v.camera = camera;
  return v;
}

std::optional<AxisEstimate> estimate_axis(std::span<const AxisView> views, const Eigen::Vector3d& flight_direction,
                                          double prior_sigma_rad) {
  const double d_norm = flight_direction.norm();
  if (!(d_norm > 0.0)) return std::nullopt;
  const Eigen::Vector3d d = flight_direction / d_norm;
  // First weights at the flight direction (the axis is within the wobble of it), then twice at
  // the estimate: the weights change with the axis only through the planes' sensitivities.
  Eigen::Vector3d at = d;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver;
  Eigen::Matrix3d m;
  for (int pass = 0; pass < 3; ++pass) {
    m = information(views, at, d, prior_sigma_rad);
    solver.compute(m);
    if (solver.info() != Eigen::Success) return std::nullopt;
    at = solver.eigenvectors().col(0);
    if (at.dot(d) < 0.0) at = -at;
  }
  const Eigen::Vector3d lambda = solver.eigenvalues();  // ascending
  // Determined only when the smallest eigenvalue stands apart: otherwise a whole circle of axes
  // fits (one plane, or coplanar planes and no prior).
  if (!(lambda[1] - lambda[0] > 1e-9 * std::max(lambda[2], 1e-300))) return std::nullopt;
  AxisEstimate out;
  out.axis = at;
  for (int k = 1; k < 3; ++k) {
    const Eigen::Vector3d e = solver.eigenvectors().col(k);
    out.covariance += e * e.transpose() / (lambda[k] - lambda[0]);
  }
  out.chi2 = std::max(0.0, lambda[0]);
  out.views = static_cast<int>(views.size());
  return out;
}

double axis_angle_between(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  // atan2 of |a×b| and a·b: accurate at small angles, where acos is not.
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

}  // namespace dartcatch::rt
