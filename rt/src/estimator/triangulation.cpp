#include "dartcatch/rt/estimator/triangulation.hpp"

#include <Eigen/Geometry>

namespace dartcatch::rt {

std::optional<Triangulation> midpoint(const Ray& a, const Ray& b) {
  // Closest points a.origin + s·da and b.origin + t·db: the segment between them is
  // perpendicular to both lines (two linear equations in s, t).
  const Eigen::Vector3d& da = a.direction;
  const Eigen::Vector3d& db = b.direction;
  const Eigen::Vector3d w = a.origin - b.origin;
  const double aa = da.dot(da);
  const double ab = da.dot(db);
  const double bb = db.dot(db);
  const double aw = da.dot(w);
  const double bw = db.dot(w);
  // denom = |da × db|²; relative to |da|²|db|² it is sin² of the angle between the lines.
  const double denom = aa * bb - ab * ab;
  constexpr double kMinSin2 = 1e-12;  // about 1e-6 rad: the depth would be meaningless
  if (!(denom > kMinSin2 * aa * bb)) return std::nullopt;
  const double s = (ab * bw - bb * aw) / denom;
  const double t = (aa * bw - ab * aw) / denom;
  const Eigen::Vector3d pa = a.origin + s * da;
  const Eigen::Vector3d pb = b.origin + t * db;
  Triangulation out;
  out.point = 0.5 * (pa + pb);
  out.gap = (pa - pb).norm();
  return out;
}

std::optional<Triangulation> triangulate(const CameraModel& camera_a, const Eigen::Vector2d& pixel_a,
                                         const Eigen::Matrix2d& cov_a, const CameraModel& camera_b,
                                         const Eigen::Vector2d& pixel_b, const Eigen::Matrix2d& cov_b) {
  auto out = midpoint(camera_a.unproject(pixel_a), camera_b.unproject(pixel_b));
  if (!out) return std::nullopt;

  // Jacobian of the midpoint w.r.t. (u_a, v_a, u_b, v_b) by central differences. The step is
  // far below the pixel noise (so the result is the local linearisation) and far above the
  // ~1e-12 accuracy of the undistortion (so rounding does not show).
  constexpr double kStepPx = 1e-3;
  Eigen::Matrix<double, 3, 4> jacobian;
  for (int column = 0; column < 4; ++column) {
    Eigen::Vector2d delta = Eigen::Vector2d::Zero();
    delta[column % 2] = kStepPx;
    const bool on_a = column < 2;
    const Ray fixed = on_a ? camera_b.unproject(pixel_b) : camera_a.unproject(pixel_a);
    const CameraModel& moved_camera = on_a ? camera_a : camera_b;
    const Eigen::Vector2d& moved_pixel = on_a ? pixel_a : pixel_b;
    const Ray plus = moved_camera.unproject(moved_pixel + delta);
    const Ray minus = moved_camera.unproject(moved_pixel - delta);
    const auto mp = on_a ? midpoint(plus, fixed) : midpoint(fixed, plus);
    const auto mm = on_a ? midpoint(minus, fixed) : midpoint(fixed, minus);
    if (!mp || !mm) return std::nullopt;
    jacobian.col(column) = (mp->point - mm->point) / (2.0 * kStepPx);
  }
  Eigen::Matrix4d pixel_cov = Eigen::Matrix4d::Zero();
  pixel_cov.topLeftCorner<2, 2>() = cov_a;
  pixel_cov.bottomRightCorner<2, 2>() = cov_b;
  const Eigen::Matrix3d cov = jacobian * pixel_cov * jacobian.transpose();
  out->covariance = 0.5 * (cov + cov.transpose());
  return out;
}

}  // namespace dartcatch::rt
