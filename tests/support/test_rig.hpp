#pragma once
// Camera calibrations the estimator, tracker and pipeline tests share: a lens, a camera placed at
// a point and looking at another (image "down" toward -y, as the simulated cell's cameras), and
// the rig of cameras right and left of the board and one above it.
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "dartcatch/drivers/camera_model.hpp"

namespace dartcatch::test {

// The simulated cell's 656x490 lens with radial distortion k1.
inline CameraCalibration cell_lens(double k1 = -0.2) {
  CameraCalibration c;
  c.image_width = 656;
  c.image_height = 490;
  c.camera_matrix << 700.0, 0.0, 330.0, 0.0, 702.0, 243.0, 0.0, 0.0, 1.0;
  c.distortion = {k1, 0.1, 0.001, -0.0005, 0.0};
  return c;
}

// `lens` placed at `centre`, its optical axis through `target`.
inline CameraCalibration looking_at(CameraCalibration lens, const Eigen::Vector3d& centre, const Eigen::Vector3d& target) {
  const Eigen::Vector3d z = (target - centre).normalized();
  const Eigen::Vector3d down(0.0, -1.0, 0.0);
  const Eigen::Vector3d y = (down - down.dot(z) * z).normalized();
  lens.rotation.row(0) = y.cross(z).transpose();
  lens.rotation.row(1) = y.transpose();
  lens.rotation.row(2) = z.transpose();
  lens.translation = -lens.rotation * centre;
  return lens;
}

// Where the rig's cameras look: 1.45 m out from the board, a little above its centre.
inline Eigen::Vector3d rig_target() { return {0.0, 0.12, 1.45}; }
// Camera c of the rig: 0 right of the board, 1 left, 2 above it.
inline Eigen::Vector3d rig_centre(int c) {
  static const Eigen::Vector3d centres[3] = {{0.45, 0.0, 0.02}, {-0.45, 0.01, 0.02}, {0.0, 0.45, 0.02}};
  return centres[c];
}

// The rig's three cameras; with `distinct_lenses` each has a slightly different distortion
// (k1 -0.2, -0.19, -0.21), else all -0.2.
inline std::vector<CameraModel> three_camera_rig(bool distinct_lenses = false) {
  const double k1[3] = {-0.2, distinct_lenses ? -0.19 : -0.2, distinct_lenses ? -0.21 : -0.2};
  std::vector<CameraModel> rig;
  for (int c = 0; c < 3; ++c) rig.emplace_back(looking_at(cell_lens(k1[c]), rig_centre(c), rig_target()));
  return rig;
}

}  // namespace dartcatch::test
