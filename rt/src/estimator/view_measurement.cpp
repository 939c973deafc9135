#include "dartcatch/rt/estimator/view_measurement.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

namespace dartcatch::rt {

namespace {
// Step for the lens Jacobian in normalised units: ~7e-4 px at fx = 700, far below the pixel
// noise (local linearisation) and far above the ~1e-12 accuracy of the undistortion.
constexpr double kStepNormalised = 1e-6;
constexpr double kMinDepthM = 0.01;
}  // namespace

std::optional<ViewMeasurement> make_view_measurement(const CameraModel& model, int camera,
                                                     const Eigen::Vector2d& pixel,
                                                     const Eigen::Matrix2d& pixel_cov, std::int64_t t_ns) {
  if (!(pixel_cov(0, 0) > 0.0) || !(pixel_cov.determinant() > 0.0)) return std::nullopt;
  const Eigen::Vector2d n = model.pixel_to_normalised(pixel);
  if (!n.allFinite()) return std::nullopt;
  // d pixel / d normalised by central differences of the forward lens model.
  Eigen::Matrix2d j;
  for (int axis = 0; axis < 2; ++axis) {
    Eigen::Vector2d delta = Eigen::Vector2d::Zero();
    delta[axis] = kStepNormalised;
    j.col(axis) = (model.distort_to_pixel(n + delta) - model.distort_to_pixel(n - delta)) / (2.0 * kStepNormalised);
  }
  const double det = j.determinant();
  if (!(std::abs(det) > 1e-9)) return std::nullopt;
  const Eigen::Matrix2d j_inv = j.inverse();

  const Eigen::Matrix3d& r = model.calibration().rotation;
  const Eigen::Vector3d& t = model.calibration().translation;
  ViewMeasurement m;
  m.h.row(0) = n.x() * r.row(2) - r.row(0);
  m.h.row(1) = n.y() * r.row(2) - r.row(1);
  m.b = Eigen::Vector2d(n.x() * t.z() - t.x(), n.y() * t.z() - t.y());
  const Eigen::Matrix2d cov = j_inv * pixel_cov * j_inv.transpose();
  m.normalised_cov = 0.5 * (cov + cov.transpose());
  m.depth_row = r.row(2).transpose();
  m.depth_offset = t.z();
  m.t_ns = t_ns;
  m.camera = camera;
  return m;
}

Eigen::Vector2d view_residual(const ViewMeasurement& m, const Eigen::Vector3d& point) { return m.h * point + m.b; }

Eigen::Matrix2d view_noise(const ViewMeasurement& m, const Eigen::Vector3d& point, double floor_m) {
  const double depth = std::max(kMinDepthM, m.depth_row.dot(point) + m.depth_offset);
  Eigen::Matrix2d noise = depth * depth * m.normalised_cov;
  if (floor_m > 0.0) noise += floor_m * floor_m * (m.h * m.h.transpose());
  return noise;
}

}  // namespace dartcatch::rt
