#include "dartcatch/drivers/camera_model.hpp"

#include <Eigen/Dense>
#include <cmath>

namespace dartcatch {

CameraModel::CameraModel(const CameraCalibration& calibration)
    : cal_(calibration),
      rotation_t_(calibration.rotation.transpose()),
      centre_(-calibration.rotation.transpose() * calibration.translation) {}

Eigen::Vector3d CameraModel::to_camera(const Eigen::Vector3d& world) const {
  return cal_.rotation * world + cal_.translation;
}

namespace {
struct Distorted {
  Eigen::Vector2d point;
  Eigen::Matrix2d jacobian;  // d(distorted normalised) / d(undistorted normalised)
};

Distorted apply_distortion(const std::array<double, 5>& d, const Eigen::Vector2d& n) {
  const double k1 = d[0], k2 = d[1], p1 = d[2], p2 = d[3], k3 = d[4];
  const double x = n.x(), y = n.y();
  const double r2 = x * x + y * y;
  const double radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
  const double dradial_dr2 = k1 + r2 * (2.0 * k2 + 3.0 * k3 * r2);
  Distorted out;
  out.point = {x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x),
               y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y};
  out.jacobian(0, 0) = radial + x * dradial_dr2 * 2.0 * x + 2.0 * p1 * y + p2 * 6.0 * x;
  out.jacobian(0, 1) = x * dradial_dr2 * 2.0 * y + 2.0 * p1 * x + p2 * 2.0 * y;
  out.jacobian(1, 0) = y * dradial_dr2 * 2.0 * x + p1 * 2.0 * x + 2.0 * p2 * y;
  out.jacobian(1, 1) = radial + y * dradial_dr2 * 2.0 * y + p1 * 6.0 * y + 2.0 * p2 * x;
  return out;
}
}  // namespace

Eigen::Vector2d CameraModel::distort_to_pixel(const Eigen::Vector2d& normalised) const {
  const Eigen::Vector2d d = apply_distortion(cal_.distortion, normalised).point;
  const Eigen::Matrix3d& k = cal_.camera_matrix;
  return {k(0, 0) * d.x() + k(0, 1) * d.y() + k(0, 2), k(1, 1) * d.y() + k(1, 2)};
}

Eigen::Vector2d CameraModel::pixel_to_normalised(const Eigen::Vector2d& pixel) const {
  const Eigen::Matrix3d& k = cal_.camera_matrix;
  const double yd = (pixel.y() - k(1, 2)) / k(1, 1);
  const double xd = (pixel.x() - k(0, 2) - k(0, 1) * yd) / k(0, 0);
  const Eigen::Vector2d target(xd, yd);
  // Newton on distort(n) = target, started at the distorted point itself.
  Eigen::Vector2d n = target;
  for (int iteration = 0; iteration < 30; ++iteration) {
    const Distorted d = apply_distortion(cal_.distortion, n);
    const Eigen::Vector2d residual = d.point - target;
    if (residual.squaredNorm() < 1e-26) break;
    n -= d.jacobian.inverse() * residual;
  }
  return n;
}

std::optional<Eigen::Vector2d> CameraModel::project(const Eigen::Vector3d& world) const {
  const Eigen::Vector3d c = to_camera(world);
  if (c.z() <= 1e-9) return std::nullopt;
  return distort_to_pixel({c.x() / c.z(), c.y() / c.z()});
}

Ray CameraModel::unproject(const Eigen::Vector2d& pixel) const {
  const Eigen::Vector2d n = pixel_to_normalised(pixel);
  return {centre_, (rotation_t_ * Eigen::Vector3d(n.x(), n.y(), 1.0)).normalized()};
}

Eigen::Matrix<double, 2, 3> CameraModel::projection_jacobian(const Eigen::Vector3d& world) const {
  const Eigen::Vector3d c = to_camera(world);
  const double iz = 1.0 / c.z();
  Eigen::Matrix<double, 2, 3> dn_dc;
  dn_dc << iz, 0.0, -c.x() * iz * iz, 0.0, iz, -c.y() * iz * iz;
  const Distorted d = apply_distortion(cal_.distortion, {c.x() * iz, c.y() * iz});
  Eigen::Matrix2d k2;
  k2 << cal_.camera_matrix(0, 0), cal_.camera_matrix(0, 1), 0.0, cal_.camera_matrix(1, 1);
  return k2 * d.jacobian * dn_dc * cal_.rotation;
}

bool CameraModel::in_image(const Eigen::Vector2d& pixel, double margin) const {
  return pixel.x() >= -0.5 + margin && pixel.y() >= -0.5 + margin &&
         pixel.x() <= cal_.image_width - 0.5 - margin && pixel.y() <= cal_.image_height - 0.5 - margin;
}

}  // namespace dartcatch
