#pragma once
// Approach 1 of the paper: the dart is at the midpoint of the shortest segment between two
// viewlines; the segment's length (the gap) says whether both cameras saw the same thing.
#include <Eigen/Core>
#include <optional>

#include "dartcatch/drivers/camera_model.hpp"

namespace dartcatch::rt {

struct Triangulation {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  double gap = 0.0;                                      // metres between the viewlines
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();  // of point, from the pixel covariances
};

// Midpoint of two viewlines; nullopt when they are (nearly) parallel.
std::optional<Triangulation> midpoint(const Ray& a, const Ray& b);

// Triangulates two detections; the covariance is J diag(cov_a, cov_b) Jᵀ with J the Jacobian
// of the midpoint with respect to the four pixel coordinates.
std::optional<Triangulation> triangulate(const CameraModel& camera_a, const Eigen::Vector2d& pixel_a,
                                         const Eigen::Matrix2d& cov_a, const CameraModel& camera_b,
                                         const Eigen::Vector2d& pixel_b, const Eigen::Matrix2d& cov_b);

}  // namespace dartcatch::rt
