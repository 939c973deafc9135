#pragma once
// The dart's 3D axis from its image axes (docs/estimator.md, section 10). A camera that sees the
// blob's principal axis (rt::Candidate::axis_angle) through the blob's centre sees a line; with
// the camera centre that line spans a plane which contains the 3D axis (as a direction: the
// plane through the camera centre parallel to the axis). Two or more planes intersect in the
// axis; an optional prior (the flight direction with the wobble's angular sigma) regularises
// views that are nearly coplanar, as the paper's side-by-side pair is for a dart flying at it.
// Allocation-free.
#include <Eigen/Core>
#include <optional>
#include <span>

#include "dartcatch/drivers/camera_model.hpp"

namespace dartcatch::rt {

struct AxisView {
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();       // unit world normal of the plane
  Eigen::Vector3d normal_rate = Eigen::Vector3d::Zero();  // d normal / d image angle, per rad
  double angle_sigma = 0.0;                               // of the image angle, rad
  int camera = 0;
};

// The plane of one camera's image axis: `pixel` (sensor px) on the axis, `angle` its direction
// from +x toward +y. nullopt when the angle is unknown (sigma not finite or not positive) or the
// lens model cannot be inverted there.
std::optional<AxisView> make_axis_view(const CameraModel& model, int camera, const Eigen::Vector2d& pixel,
                                       double angle, double angle_sigma);

struct AxisEstimate {
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  // unit, signed toward the flight direction
  // Of the axis, rad² (rank 2: perpendicular to the axis). The tip's offset from the centre of
  // mass at distance L has covariance L² · this.
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  double chi2 = 0.0;  // the views' and prior's weighted squared residuals at the estimate
  int views = 0;
};

// Weighted least squares on the unit sphere: minimises Σ (n_i·a)² / s_i² + |a − (a·d)d|² / σp²
// over unit a, s_i² = (ṅ_i·a)² σ_i² the residual's variance from the image angle's sigma
// (re-weighted at the estimate), d = the flight direction (also the sign of the result) and σp =
// prior_sigma_rad (<= 0: no prior). nullopt when the views and the prior do not determine the
// axis (one view without a prior, coplanar planes).
std::optional<AxisEstimate> estimate_axis(std::span<const AxisView> views, const Eigen::Vector3d& flight_direction,
                                          double prior_sigma_rad);

// Angle between two axes in radians, in [0, pi].
double axis_angle_between(const Eigen::Vector3d& a, const Eigen::Vector3d& b);

}  // namespace dartcatch::rt
