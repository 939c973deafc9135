#pragma once
// The paper's Approach 2: one camera's detection as two planes through the camera centre that
// contain the viewline. With normalised image coordinates (xn, yn) of the detection and the
// camera's X_cam = R X + T, the point X satisfies
//     (xn r3 − r1)·X + (xn t3 − t1) = 0,   (yn r3 − r2)·X + (yn t3 − t2) = 0,
// linear in X (and so in the filter state). For the true point the residual of the measured
// (xn, yn) is exactly depth·(error of xn, yn), depth = r3·X + t3: the constraint noise is the
// pixel covariance mapped to normalised coordinates, scaled by depth². Allocation-free.
#include <Eigen/Core>
#include <cstdint>
#include <optional>

#include "dartcatch/drivers/camera_model.hpp"
#include "dartcatch/rt/estimator/dart_axis.hpp"

namespace dartcatch::rt {

struct ViewMeasurement {
  Eigen::Matrix<double, 2, 3> h = Eigen::Matrix<double, 2, 3>::Zero();  // plane normals (rows)
  Eigen::Vector2d b = Eigen::Vector2d::Zero();                          // h X + b = 0 on the viewline
  Eigen::Matrix2d normalised_cov = Eigen::Matrix2d::Zero();             // of (xn, yn), from the pixel's
  Eigen::Vector3d depth_row = Eigen::Vector3d::Zero();                  // depth(X) = depth_row·X + depth_offset
  double depth_offset = 0.0;
  std::int64_t t_ns = 0;  // mid-exposure of this camera's frame
  int camera = 0;
  // The blob's image axis as a plane containing the dart's 3D axis (centre-of-mass model,
  // docs/estimator.md section 10); has_axis is false when the detector could not tell.
  AxisView axis{};
  bool has_axis = false;
};

// nullopt when the pixel's covariance is not positive definite or the lens model cannot be
// inverted there.
std::optional<ViewMeasurement> make_view_measurement(const CameraModel& model, int camera,
                                                     const Eigen::Vector2d& pixel,
                                                     const Eigen::Matrix2d& pixel_cov, std::int64_t t_ns);

// h X + b: zero for a point on the viewline.
Eigen::Vector2d view_residual(const ViewMeasurement& m, const Eigen::Vector3d& point);

// Covariance of the residual for a point near `point`: depth² · normalised_cov plus the
// isotropic 3D floor (σ = floor_m) seen through h. The depth is clamped to >= 1 cm.
Eigen::Matrix2d view_noise(const ViewMeasurement& m, const Eigen::Vector3d& point, double floor_m);

}  // namespace dartcatch::rt
