#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>
#include <vector>

#include "dartcatch/rt/estimator/triangulation.hpp"

namespace dartcatch::rt {
namespace {

// A camera of the paper's rig: 656x490, f ≈ 700 px, strong barrel distortion, standing beside
// the board and looking toward the thrower.
CameraModel rig_camera(const Eigen::Vector3d& centre, const Eigen::Vector3d& target) {
  CameraCalibration c;
  c.image_width = 656;
  c.image_height = 490;
  c.camera_matrix << 700.0, 0.0, 328.0, 0.0, 702.0, 245.0, 0.0, 0.0, 1.0;
  c.distortion = {-0.2, 0.05, 0.0005, -0.0003, 0.0};
  const Eigen::Vector3d forward = (target - centre).normalized();
  const Eigen::Vector3d right = forward.cross(Eigen::Vector3d::UnitY()).normalized();
  const Eigen::Vector3d down = forward.cross(right);
  c.rotation.row(0) = right.transpose();
  c.rotation.row(1) = down.transpose();
  c.rotation.row(2) = forward.transpose();
  c.translation = -c.rotation * centre;
  return CameraModel(c);
}

struct Rig {
  CameraModel a = rig_camera({-0.45, 0.0, 0.02}, {0.0, 0.05, 1.6});
  CameraModel b = rig_camera({0.45, 0.0, 0.02}, {0.0, 0.05, 1.6});
};

TEST(Midpoint, ExactOnIntersectingLines) {
  const Eigen::Vector3d p(0.3, -0.2, 1.7);
  const Ray a{{-1.0, 0.5, 0.0}, (p - Eigen::Vector3d(-1.0, 0.5, 0.0)).normalized()};
  const Ray b{{2.0, 0.1, -0.3}, (p - Eigen::Vector3d(2.0, 0.1, -0.3)).normalized()};
  const auto m = midpoint(a, b);
  ASSERT_TRUE(m.has_value());
  EXPECT_NEAR((m->point - p).norm(), 0.0, 1e-12);
  EXPECT_NEAR(m->gap, 0.0, 1e-12);
}

TEST(Midpoint, GapAndCentreOfSkewLines) {
  // x axis at y = 0, and a line along z through (0.4, 0.07, 0): closest points (0.4, 0, 0)
  // and (0.4, 0.07, 0), 7 cm apart.
  const Ray a{{-2.0, 0.0, 0.0}, Eigen::Vector3d::UnitX()};
  const Ray b{{0.4, 0.07, 3.0}, -Eigen::Vector3d::UnitZ()};
  const auto m = midpoint(a, b);
  ASSERT_TRUE(m.has_value());
  EXPECT_NEAR(m->gap, 0.07, 1e-12);
  EXPECT_NEAR((m->point - Eigen::Vector3d(0.4, 0.035, 0.0)).norm(), 0.0, 1e-12);
}

TEST(Midpoint, ParallelLinesHaveNoMidpoint) {
  const Eigen::Vector3d d = Eigen::Vector3d(0.2, 0.1, 1.0).normalized();
  EXPECT_FALSE(midpoint({{0.0, 0.0, 0.0}, d}, {{0.5, 0.0, 0.0}, d}).has_value());
  EXPECT_FALSE(midpoint({{0.0, 0.0, 0.0}, d}, {{0.5, 0.0, 0.0}, -d}).has_value());
  // Just beyond the threshold (1e-4 rad) a midpoint exists.
  const Eigen::Vector3d tilted = (d + Eigen::Vector3d(1e-4, 0.0, 0.0)).normalized();
  EXPECT_TRUE(midpoint({{0.0, 0.0, 0.0}, d}, {{0.5, 0.0, 0.0}, tilted}).has_value());
}

std::vector<Eigen::Vector3d> flight_volume_points(const Rig& rig) {
  std::vector<Eigen::Vector3d> points;
  for (double z = 0.3; z <= 2.61; z += 0.3) {
    for (double x = -0.5; x <= 0.51; x += 0.25) {
      for (double y = -0.3; y <= 0.61; y += 0.3) {
        const Eigen::Vector3d p(x, y, z);
        const auto pa = rig.a.project(p);
        const auto pb = rig.b.project(p);
        if (pa && pb && rig.a.in_image(*pa) && rig.b.in_image(*pb)) points.push_back(p);
      }
    }
  }
  return points;
}

TEST(Triangulate, ExactOnNoiseFreeDistortedViews) {
  const Rig rig;
  const auto points = flight_volume_points(rig);
  ASSERT_GT(points.size(), 60u);
  const Eigen::Matrix2d cov = 0.25 * Eigen::Matrix2d::Identity();
  for (const Eigen::Vector3d& p : points) {
    const auto t = triangulate(rig.a, *rig.a.project(p), cov, rig.b, *rig.b.project(p), cov);
    ASSERT_TRUE(t.has_value());
    EXPECT_NEAR((t->point - p).norm(), 0.0, 1e-9) << p.transpose();
    EXPECT_NEAR(t->gap, 0.0, 1e-9);
    // Depth is the weak direction of a 0.9 m baseline: its variance dominates and grows with z.
    EXPECT_GT(t->covariance(2, 2), t->covariance(0, 0));
  }
}

TEST(Triangulate, PointsSeenByDifferentThingsHaveAGap) {
  const Rig rig;
  const Eigen::Vector3d p(0.1, 0.2, 1.5);
  const Eigen::Vector2d pa = *rig.a.project(p);
  const Eigen::Vector2d pb = *rig.b.project(p) + Eigen::Vector2d(0.0, 30.0);  // 30 px lower
  const auto t = triangulate(rig.a, pa, Eigen::Matrix2d::Identity(), rig.b, pb, Eigen::Matrix2d::Identity());
  ASSERT_TRUE(t.has_value());
  EXPECT_GT(t->gap, 0.03);  // 30 px at ~1.5 m and f = 700 is ~6 cm; the midpoint splits it
}

// Eigenvalues of the Monte-Carlo sample covariance whitened by the predicted one (scaled by
// `predicted_scale`): all near 1 when the first-order covariance is right.
Eigen::Vector3d whitened_spread(const Rig& rig, const Eigen::Vector3d& p, const Eigen::Matrix2d& cov_a,
                                const Eigen::Matrix2d& cov_b, std::uint32_t seed, double predicted_scale = 1.0) {
  const Eigen::Vector2d pa = *rig.a.project(p);
  const Eigen::Vector2d pb = *rig.b.project(p);
  const auto predicted = triangulate(rig.a, pa, cov_a, rig.b, pb, cov_b);
  EXPECT_TRUE(predicted.has_value());
  if (!predicted) return Eigen::Vector3d::Zero();

  std::mt19937 rng(seed);
  std::normal_distribution<double> normal;
  const Eigen::Matrix2d la = cov_a.llt().matrixL();
  const Eigen::Matrix2d lb = cov_b.llt().matrixL();
  constexpr int kSamples = 20000;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  Eigen::Matrix3d sum_sq = Eigen::Matrix3d::Zero();
  for (int i = 0; i < kSamples; ++i) {
    const Eigen::Vector2d na = la * Eigen::Vector2d(normal(rng), normal(rng));
    const Eigen::Vector2d nb = lb * Eigen::Vector2d(normal(rng), normal(rng));
    const auto m = midpoint(rig.a.unproject(pa + na), rig.b.unproject(pb + nb));
    EXPECT_TRUE(m.has_value());
    if (!m) return Eigen::Vector3d::Zero();
    const Eigen::Vector3d d = m->point - p;
    sum += d;
    sum_sq += d * d.transpose();
  }
  const Eigen::Vector3d mean = sum / kSamples;
  const Eigen::Matrix3d sample = sum_sq / kSamples - mean * mean.transpose();

  const Eigen::Matrix3d cov = predicted_scale * predicted->covariance;
  const Eigen::Matrix3d l_inv = cov.llt().matrixL().solve(Eigen::Matrix3d::Identity());
  const Eigen::Matrix3d whitened = l_inv * sample * l_inv.transpose();
  return Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(whitened).eigenvalues();
}

TEST(Triangulate, CovarianceMatchesMonteCarlo) {
  const Rig rig;
  Eigen::Matrix2d anisotropic;
  anisotropic << 0.5, 0.15, 0.15, 0.2;
  const Eigen::Matrix2d round = 0.09 * Eigen::Matrix2d::Identity();
  const std::vector<Eigen::Vector3d> spreads = {
      whitened_spread(rig, {0.0, 0.1, 1.8}, round, round, 11),
      whitened_spread(rig, {0.25, -0.1, 0.9}, anisotropic, 0.3 * Eigen::Matrix2d::Identity(), 12),
      whitened_spread(rig, {-0.2, 0.3, 2.5}, 0.2 * Eigen::Matrix2d::Identity(), anisotropic, 13)};
  for (const Eigen::Vector3d& e : spreads) {
    EXPECT_GT(e.minCoeff(), 0.9) << e.transpose();
    EXPECT_LT(e.maxCoeff(), 1.1) << e.transpose();
  }
}

TEST(Triangulate, MonteCarloComparisonDetectsAWrongCovariance) {
  // Guards the test above: a covariance 20 % too small or too large is caught.
  const Rig rig;
  const Eigen::Matrix2d round = 0.09 * Eigen::Matrix2d::Identity();
  EXPECT_GT(whitened_spread(rig, {0.0, 0.1, 1.8}, round, round, 11, 0.8).maxCoeff(), 1.1);
  EXPECT_LT(whitened_spread(rig, {0.0, 0.1, 1.8}, round, round, 11, 1.2).minCoeff(), 0.9);
}

}  // namespace
}  // namespace dartcatch::rt
