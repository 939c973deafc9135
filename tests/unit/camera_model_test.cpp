#include "dartcatch/drivers/camera_model.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

namespace dartcatch {
namespace {

CameraCalibration distorted_camera() {
  CameraCalibration c;
  c.image_width = 656;
  c.image_height = 490;
  c.camera_matrix << 700.0, 0.0, 330.0, 0.0, 705.0, 240.0, 0.0, 0.0, 1.0;
  c.distortion = {-0.21, 0.12, 0.0011, -0.0007, -0.02};
  c.rotation = Eigen::AngleAxisd(0.3, Eigen::Vector3d(0.2, 1.0, 0.1).normalized()).toRotationMatrix();
  c.translation = Eigen::Vector3d(0.1, -0.05, 0.4);
  return c;
}

TEST(CameraModel, ProjectUnprojectRoundTripWithDistortion) {
  const CameraModel cam(distorted_camera());
  for (int v = 5; v < 490; v += 37) {
    for (int u = 3; u < 656; u += 41) {
      const Eigen::Vector2d pixel(u + 0.25, v + 0.75);
      const Ray ray = cam.unproject(pixel);
      const Eigen::Vector3d world = ray.origin + 2.3 * ray.direction;
      const auto back = cam.project(world);
      ASSERT_TRUE(back.has_value());
      EXPECT_NEAR((*back - pixel).norm(), 0.0, 1e-7) << "pixel " << u << "," << v;
    }
  }
}

TEST(CameraModel, PointBehindCameraDoesNotProject) {
  const CameraModel cam(distorted_camera());
  const Ray ray = cam.unproject({300.0, 200.0});
  EXPECT_FALSE(cam.project(ray.origin - 1.0 * ray.direction).has_value());
}

TEST(CameraModel, JacobianMatchesFiniteDifferences) {
  const CameraModel cam(distorted_camera());
  const Ray ray = cam.unproject({100.0, 400.0});
  const Eigen::Vector3d p = ray.origin + 1.7 * ray.direction;
  const Eigen::Matrix<double, 2, 3> j = cam.projection_jacobian(p);
  for (int axis = 0; axis < 3; ++axis) {
    Eigen::Vector3d d = Eigen::Vector3d::Zero();
    d[axis] = 1e-6;
    const Eigen::Vector2d numeric = (*cam.project(p + d) - *cam.project(p - d)) / 2e-6;
    EXPECT_NEAR((numeric - j.col(axis)).norm(), 0.0, 1e-3);
  }
}

}  // namespace
}  // namespace dartcatch
