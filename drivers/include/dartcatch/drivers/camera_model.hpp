#pragma once
// Pinhole camera with OpenCV's 5-coefficient distortion model (k1 k2 p1 p2 k3).
// Extrinsics follow OpenCV: X_cam = R * X_world + T. Pixel centres are at integer
// coordinates (OpenCV convention). All functions are allocation-free and may run in the loop.
#include <Eigen/Core>
#include <array>
#include <optional>

namespace dartcatch {

struct CameraCalibration {
  int image_width = 0;
  int image_height = 0;
  Eigen::Matrix3d camera_matrix = Eigen::Matrix3d::Identity();  // fx 0 cx; 0 fy cy; 0 0 1
  std::array<double, 5> distortion{};                           // k1 k2 p1 p2 k3
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
};

struct Ray {
  Eigen::Vector3d origin;     // camera centre in the world
  Eigen::Vector3d direction;  // unit length
};

class CameraModel {
 public:
  CameraModel() = default;
  explicit CameraModel(const CameraCalibration& calibration);

  const CameraCalibration& calibration() const { return cal_; }
  Eigen::Vector3d centre() const { return centre_; }

  Eigen::Vector3d to_camera(const Eigen::Vector3d& world) const;
  // Normalised image coordinates (x/z, y/z) -> distorted pixel.
  Eigen::Vector2d distort_to_pixel(const Eigen::Vector2d& normalised) const;
  // Distorted pixel -> normalised coordinates (Newton iteration; exact to ~1e-12).
  Eigen::Vector2d pixel_to_normalised(const Eigen::Vector2d& pixel) const;

  // World point -> pixel; nullopt when the point is not in front of the camera.
  std::optional<Eigen::Vector2d> project(const Eigen::Vector3d& world) const;
  // Pixel -> viewline in the world.
  Ray unproject(const Eigen::Vector2d& pixel) const;
  // 2x3 Jacobian of project() at a world point in front of the camera.
  Eigen::Matrix<double, 2, 3> projection_jacobian(const Eigen::Vector3d& world) const;
  bool in_image(const Eigen::Vector2d& pixel, double margin = 0.0) const;

 private:
  CameraCalibration cal_{};
  Eigen::Matrix3d rotation_t_ = Eigen::Matrix3d::Identity();
  Eigen::Vector3d centre_ = Eigen::Vector3d::Zero();
};

}  // namespace dartcatch
