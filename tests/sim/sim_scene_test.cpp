// Throw physics and the default rig's field of view.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "dartcatch/drivers/sim/scene.hpp"

namespace dartcatch::sim {
namespace {

SceneConfig scene(std::uint64_t seed, int throws) {
  SceneConfig c;
  c.seed = seed;
  c.throws = throws;
  return c;
}

TEST(SimScene, CentreOfMassFollowsTheParabola) {
  const DartGeometry g;
  const auto throws = generate_throws(scene(7, 5), g);
  ASSERT_EQ(throws.size(), 5u);
  for (const Throw& t : throws) {
    for (double s : {0.0, 0.05, 0.13, 0.21, 0.3}) {
      const auto ns = t.release_ns + static_cast<std::int64_t>(s * 1e9);
      const double dt = static_cast<double>(ns - t.release_ns) * 1e-9;
      const Eigen::Vector3d expected =
          t.release_com + t.velocity * dt + Eigen::Vector3d(0.0, -0.5 * kGravity * dt * dt, 0.0);
      EXPECT_NEAR((dart_pose(t, ns).com - expected).norm(), 0.0, 1e-12);
    }
  }
}

TEST(SimScene, PoseIsARigidOrthonormalBody) {
  const DartGeometry g;
  const auto throws = generate_throws(scene(3, 3), g);
  for (const Throw& t : throws) {
    for (std::int64_t ns = t.release_ns; ns < t.impact_ns; ns += 17'000'000) {
      const DartPose p = dart_pose(t, ns);
      EXPECT_NEAR(p.axis.norm(), 1.0, 1e-12);
      EXPECT_NEAR(p.up.norm(), 1.0, 1e-12);
      EXPECT_NEAR(p.axis.dot(p.up), 0.0, 1e-12);
      EXPECT_NEAR((p.tip(g) - p.tail(g)).norm(), g.flight_centre_from_tip(), 1e-12);
      EXPECT_LT(p.axis.z(), -0.8);  // flying tip first toward the board
    }
  }
}

TEST(SimScene, WobbleTiltsTheAxisWithinItsAmplitude) {
  const DartGeometry g;
  SceneConfig c = scene(11, 10);
  c.wobble_max_deg = 20.0;
  const auto throws = generate_throws(c, g);
  double largest = 0.0;
  for (const Throw& t : throws) {
    const double bound = std::hypot(t.wobble_amplitude_rad[0], t.wobble_amplitude_rad[1]);
    for (std::int64_t ns = t.release_ns; ns < t.impact_ns; ns += 3'000'000) {
      const DartPose p = dart_pose(t, ns);
      const double s = static_cast<double>(ns - t.release_ns) * 1e-9;
      const Eigen::Vector3d v = t.velocity + Eigen::Vector3d(0.0, -kGravity * s, 0.0);
      const double tilt = std::acos(std::clamp(p.axis.dot(v.normalized()), -1.0, 1.0));
      EXPECT_LE(tilt, bound + 1e-9);
      largest = std::max(largest, tilt);
    }
  }
  EXPECT_GT(largest, 5.0 * 3.14159 / 180.0);  // wobble is really there
}

TEST(SimScene, TipHitsTheBoardAtTheRecordedImpact) {
  const DartGeometry g;
  const SceneConfig c = scene(42, 30);
  const auto throws = generate_throws(c, g);
  std::int64_t previous_impact = 0;
  for (const Throw& t : throws) {
    const Eigen::Vector3d tip = dart_pose(t, t.impact_ns).tip(g);
    EXPECT_LT(std::abs(tip.z()), 1e-6);
    EXPECT_NEAR(tip.x(), t.impact_xy.x(), 1e-12);
    EXPECT_NEAR(tip.y(), t.impact_xy.y(), 1e-12);
    EXPECT_GT(dart_pose(t, t.impact_ns - 1'000'000).tip(g).z(), 0.0);
    // Wobble moves the tip a little off the aimed point, never off the board by much.
    EXPECT_LE(t.impact_xy.norm(), c.board_radius + 0.01);
    const double speed = t.velocity.norm();
    EXPECT_GE(speed, c.speed_min - 1e-9);
    EXPECT_LE(speed, c.speed_max + 1e-9);
    EXPECT_NEAR(t.release_com.z(), c.throw_distance, 1e-12);
    EXPECT_GE(t.release_ns, previous_impact);
    if (t.id > 0) {
      EXPECT_NEAR(static_cast<double>(t.release_ns - previous_impact), c.gap_between_throws_s * 1e9, 1.0);
    } else {
      EXPECT_GT(t.release_ns, 1'000'000'000);
    }
    previous_impact = t.impact_ns;
  }
}

TEST(SimScene, WithoutWobbleTheTipHitsTheAimedDisc) {
  const DartGeometry g;
  SceneConfig c = scene(5, 40);
  c.wobble_max_deg = 0.0;
  for (const Throw& t : generate_throws(c, g)) EXPECT_LE(t.impact_xy.norm(), c.board_radius + 1e-6);
}

TEST(SimScene, SameSeedSameThrowsOtherSeedOtherThrows) {
  const DartGeometry g;
  const auto a = generate_throws(scene(9, 6), g);
  const auto b = generate_throws(scene(9, 6), g);
  const auto c = generate_throws(scene(10, 6), g);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].release_ns, b[i].release_ns);
    EXPECT_EQ(a[i].impact_ns, b[i].impact_ns);
    EXPECT_EQ(a[i].velocity, b[i].velocity);
    EXPECT_EQ(a[i].impact_xy, b[i].impact_xy);
    EXPECT_EQ(a[i].roll_rate_rad_s, b[i].roll_rate_rad_s);
  }
  EXPECT_NE(a[0].velocity, c[0].velocity);
  EXPECT_NE(a[0].impact_xy, c[0].impact_xy);
}

TEST(SimScene, DefaultRigIsOpenCvConvention) {
  SceneConfig c;
  c.cameras = 4;
  const auto rig = default_rig(c);
  ASSERT_EQ(rig.size(), 4u);
  for (const CameraCalibration& cal : rig) {
    EXPECT_EQ(cal.image_width, 656);
    EXPECT_EQ(cal.image_height, 490);
    EXPECT_NEAR((cal.rotation * cal.rotation.transpose() - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-12);
    EXPECT_NEAR(cal.rotation.determinant(), 1.0, 1e-12);
    const CameraModel cam(cal);
    EXPECT_NEAR(cam.centre().z(), 0.02, 0.01);
    // A point above the aim point appears higher in the image (y down).
    const auto low = cam.project({0.0, 0.0, 1.5});
    const auto high = cam.project({0.0, 0.3, 1.5});
    ASSERT_TRUE(low && high);
    EXPECT_LT(high->y(), low->y());
  }
  const CameraModel cam0(rig[0]), cam1(rig[1]);
  EXPECT_GT(cam0.centre().x(), 0.3);
  EXPECT_LT(cam1.centre().x(), -0.3);
}

// Tail visible in every camera of the pair while it flies from 2.2 m down to 0.9 m.
TEST(SimScene, FlightIsInViewOfBothCamerasOverTheTrackedRange) {
  const DartGeometry g;
  const SceneConfig c = scene(2024, 50);
  const auto rig = default_rig(c);
  double worst_near = 0.0, worst_far = 10.0;
  for (const Throw& t : generate_throws(c, g)) {
    for (const CameraCalibration& cal : rig) {
      const CameraModel cam(cal);
      double near = 10.0, far = 0.0;  // visible tail z interval, contiguous from far
      bool started = false, ended = false;
      for (std::int64_t ns = t.release_ns; ns <= t.impact_ns; ns += 1'000'000) {
        const Eigen::Vector3d tail = dart_pose(t, ns).tail(g);
        const auto px = cam.project(tail);
        const bool visible = px && cam.in_image(*px, 2.0);
        if (visible && !ended) {
          if (!started) far = tail.z();
          started = true;
          near = tail.z();
        } else if (started) {
          ended = true;
        }
      }
      worst_far = std::min(worst_far, far);
      worst_near = std::max(worst_near, near);
      EXPECT_GE(far, 2.2) << "throw " << t.id;
      EXPECT_LE(near, 0.9) << "throw " << t.id;
    }
  }
  std::printf("visible tail z: from at least %.2f m down to at most %.2f m\n", worst_far, worst_near);
}

}  // namespace
}  // namespace dartcatch::sim
