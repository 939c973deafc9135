// The dart's 3D axis from its image axes (rt/estimator/dart_axis.hpp): noise-free views give
// the axis exactly; with noisy image angles the stated covariance is what the errors show (mean
// NEES ≈ 2 for the axis' two degrees of freedom), with and without the flight-direction prior.
// Cameras are made here, like the cell's: two beside the board and one above, with lens
// distortion.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <random>
#include <tuple>
#include <vector>

#include "dartcatch/rt/estimator/dart_axis.hpp"
#include "test_rig.hpp"

namespace dartcatch::rt {
namespace {

std::vector<CameraModel> rig() { return test::three_camera_rig(true); }

constexpr double kDeg = std::numbers::pi / 180.0;

// The image of the axis through `point`: the pixel and the tangent's angle there.
struct ImageAxis {
  Eigen::Vector2d pixel;
  double angle;
};

ImageAxis image_axis(const CameraModel& camera, const Eigen::Vector3d& point, const Eigen::Vector3d& axis) {
  const double h = 1e-5;  // m: the projected curve's tangent by central differences
  const Eigen::Vector2d p = *camera.project(point);
  const Eigen::Vector2d d = *camera.project(point + h * axis) - *camera.project(point - h * axis);
  return {p, std::atan2(d.y(), d.x())};
}

std::vector<AxisView> views_of(const std::vector<CameraModel>& cams, const Eigen::Vector3d& point,
                               const Eigen::Vector3d& axis, double sigma, std::mt19937_64* rng) {
  std::vector<AxisView> views;
  std::normal_distribution<double> normal(0.0, 1.0);
  for (std::size_t c = 0; c < cams.size(); ++c) {
    const ImageAxis seen = image_axis(cams[c], point, axis);
    const double noise = rng != nullptr ? sigma * normal(*rng) : 0.0;
    const auto v = make_axis_view(cams[c], static_cast<int>(c), seen.pixel, seen.angle + noise, sigma);
    EXPECT_TRUE(v.has_value());
    if (v) views.push_back(*v);
  }
  return views;
}

// Tangent-plane error of an estimate against the truth, whitened by its covariance.
double nees(const AxisEstimate& e, const Eigen::Vector3d& truth) {
  const Eigen::Vector3d delta = truth - truth.dot(e.axis) * e.axis;
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(e.covariance, Eigen::ComputeFullU | Eigen::ComputeFullV);
  double out = 0.0;
  for (int k = 0; k < 2; ++k) {
    const double along = svd.matrixU().col(k).dot(delta);
    out += along * along / svd.singularValues()[k];
  }
  return out;
}

Eigen::Vector3d tilted(const Eigen::Vector3d& direction, double tilt_a, double tilt_b) {
  const Eigen::Vector3d d = direction.normalized();
  const Eigen::Vector3d u = d.unitOrthogonal();
  const Eigen::Vector3d w = d.cross(u);
  return (d + std::tan(tilt_a) * u + std::tan(tilt_b) * w).normalized();
}

TEST(DartAxis, NoiseFreeViewsGiveTheAxisExactly) {
  const std::vector<CameraModel> cams = rig();
  const Eigen::Vector3d flight(-0.05, 0.2, -1.0);
  double worst = 0.0;
  for (const Eigen::Vector3d& point : {Eigen::Vector3d(0.05, 0.2, 2.0), Eigen::Vector3d(-0.1, 0.1, 0.8),
                                       Eigen::Vector3d(0.12, -0.05, 0.35)}) {
    for (const auto& [ta, tb] : {std::pair{25.0, 0.0}, std::pair{-10.0, 20.0}, std::pair{5.0, -30.0}}) {
      const Eigen::Vector3d axis = tilted(flight, ta * kDeg, tb * kDeg);
      for (const std::size_t count : {std::size_t{2}, std::size_t{3}}) {
        const std::vector<CameraModel> used(cams.begin(), cams.begin() + static_cast<std::ptrdiff_t>(count));
        const std::vector<AxisView> views = views_of(used, point, axis, 1.0 * kDeg, nullptr);
        const auto e = estimate_axis(views, flight, 0.0);
        ASSERT_TRUE(e.has_value());
        EXPECT_GT(e->axis.dot(flight), 0.0) << "signed toward the flight";
        const double error = axis_angle_between(e->axis, axis);
        worst = std::max(worst, error);
        EXPECT_LT(error, 1e-6) << "point " << point.transpose() << " tilt " << ta << "," << tb << " views " << count;
        EXPECT_NEAR(e->axis.norm(), 1.0, 1e-12);
        EXPECT_NEAR((e->covariance * e->axis).norm(), 0.0, 1e-9 * e->covariance.norm());
      }
    }
  }
  std::printf("[axis] noise-free: worst error %.3g rad\n", worst);
}

TEST(DartAxis, OneViewWithoutPriorIsRefusedAndThePriorAloneGivesTheFlightDirection) {
  const std::vector<CameraModel> cams = rig();
  const Eigen::Vector3d point(0.0, 0.15, 1.5), flight(0.0, 0.1, -1.0);
  const std::vector<AxisView> views = views_of(cams, point, tilted(flight, 0.2, 0.1), 1.0 * kDeg, nullptr);
  EXPECT_FALSE(estimate_axis(std::span(views).first(1), flight, 0.0).has_value());
  EXPECT_FALSE(estimate_axis({}, flight, 0.0).has_value());
  EXPECT_FALSE(estimate_axis(views, Eigen::Vector3d::Zero(), 0.0).has_value());
  const auto prior_only = estimate_axis({}, flight, 10.0 * kDeg);
  ASSERT_TRUE(prior_only.has_value());
  EXPECT_LT(axis_angle_between(prior_only->axis, flight.normalized()), 1e-12);
  EXPECT_NEAR(prior_only->covariance.trace(), 2.0 * std::pow(10.0 * kDeg, 2), 1e-12);
  // One view and the prior: determined, and tighter than the prior alone.
  const auto one = estimate_axis(std::span(views).first(1), flight, 10.0 * kDeg);
  ASSERT_TRUE(one.has_value());
  EXPECT_LT(one->covariance.trace(), prior_only->covariance.trace());
  EXPECT_FALSE(make_axis_view(cams[0], 0, {300.0, 200.0}, 0.3, 0.0).has_value());
  EXPECT_FALSE(make_axis_view(cams[0], 0, {300.0, 200.0}, 0.3, std::nan("")).has_value());
}

// Monte Carlo of the stated covariance: NEES over many noisy runs must average 2 (2 dof).
struct MonteCarlo {
  double mean_nees = 0.0;
  double median_error_deg = 0.0;
};

MonteCarlo run_monte_carlo(const std::vector<CameraModel>& cams, const Eigen::Vector3d& point,
                           const Eigen::Vector3d& flight, double angle_sigma, double prior_sigma, bool axis_from_prior,
                           int runs, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<double> errors;
  double sum = 0.0;
  for (int r = 0; r < runs; ++r) {
    // With a prior the truth is drawn from it (so that the prior is honest); without, a fixed tilt.
    const Eigen::Vector3d axis = axis_from_prior ? tilted(flight, prior_sigma * normal(rng), prior_sigma * normal(rng))
                                                 : tilted(flight, 20.0 * kDeg, -15.0 * kDeg);
    const std::vector<AxisView> views = views_of(cams, point, axis, angle_sigma, &rng);
    const auto e = estimate_axis(views, flight, axis_from_prior ? prior_sigma : 0.0);
    EXPECT_TRUE(e.has_value());
    if (!e) continue;
    sum += nees(*e, axis);
    errors.push_back(axis_angle_between(e->axis, axis) / kDeg);
  }
  std::sort(errors.begin(), errors.end());
  return {sum / runs, errors[errors.size() / 2]};
}

TEST(DartAxis, StatedCovarianceMatchesAMonteCarloWithoutPrior) {
  const std::vector<CameraModel> all = rig();
  const std::vector<CameraModel> pair(all.begin(), all.begin() + 2);
  const Eigen::Vector3d flight(0.0, 0.1, -1.0);
  // The linear regime (the stated covariance is first order): two cameras, whose planes meet at
  // a small angle, need small image errors for it; three cameras are well conditioned.
  for (const auto& [cams, name, sigma] : {std::tuple{pair, "two cameras", 0.3}, std::tuple{all, "three cameras", 1.5}}) {
    const MonteCarlo mc = run_monte_carlo(cams, {0.05, 0.12, 0.9}, flight, sigma * kDeg, 0.0, false, 4000, 11);
    std::printf("[axis] %s, image sigma %.1f deg, no prior: mean NEES %.3f, median error %.2f deg\n", name, sigma,
                mc.mean_nees, mc.median_error_deg);
    EXPECT_GT(mc.mean_nees, 1.85) << name;
    EXPECT_LT(mc.mean_nees, 2.15) << name;
  }
  // Beyond it the two-camera intersection's errors grow faster than the first order says.
  const MonteCarlo wide = run_monte_carlo(pair, {0.05, 0.12, 0.9}, flight, 1.5 * kDeg, 0.0, false, 4000, 13);
  std::printf("[axis] two cameras, image sigma 1.5 deg, no prior: mean NEES %.3f, median error %.2f deg\n",
              wide.mean_nees, wide.median_error_deg);
  EXPECT_GT(wide.mean_nees, 1.85);
}

TEST(DartAxis, StatedCovarianceMatchesAMonteCarloWithThePrior) {
  // The paper's pair and a dart flying at it: the planes nearly coincide, the prior decides
  // what they leave open, and the result must still be consistent and better than the prior.
  const std::vector<CameraModel> all = rig();
  const std::vector<CameraModel> pair(all.begin(), all.begin() + 2);
  const Eigen::Vector3d flight(0.02, 0.05, -1.0);
  const double prior = 12.0 * kDeg;
  for (const double sigma : {1.0, 3.0}) {
    const MonteCarlo mc = run_monte_carlo(pair, {0.03, 0.1, 1.6}, flight, sigma * kDeg, prior, true, 4000, 12);
    std::printf("[axis] two cameras, image sigma %.0f deg, prior 12 deg: mean NEES %.3f, median error %.2f deg\n",
                sigma, mc.mean_nees, mc.median_error_deg);
    // The prior alone: median of a 2-D Rayleigh with sigma 12 deg is 12·sqrt(2 ln 2) = 14.1 deg.
    EXPECT_LT(mc.median_error_deg, 12.0);
    if (sigma > 1.0) continue;  // printed: how far the first order holds
    EXPECT_GT(mc.mean_nees, 1.85);
    EXPECT_LT(mc.mean_nees, 2.15);
  }
}

}  // namespace
}  // namespace dartcatch::rt
