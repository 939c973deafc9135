// Is the hit covariance honest? When the world follows the filter's own model (white
// acceleration noise of density q, Gaussian measurement noise of covariance R, no floor), the
// normalised estimation error squared of the hit point is χ² with 2 degrees of freedom: its
// mean over many throws must be near 2. Too small: the covariance is pessimistic; too large:
// overconfident (the robot would trust a bad prediction).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <optional>
#include <random>

#include "dartcatch/rt/estimator/trajectory_manager.hpp"

namespace dartcatch::rt {
namespace {

constexpr std::int64_t kStepNs = 20'000'000;

class World {
 public:
  World(double q, const Eigen::Matrix3d& r, std::uint32_t seed) : q_(q), r_chol_(r.llt().matrixL()), rng_(seed) {}

  // Moves the true state over h seconds with exactly discretised white acceleration noise.
  void fly(State6& x, double h) {
    x = transition_matrix(h) * x + gravity_input(h);
    Eigen::Matrix2d axis_cov;
    axis_cov << h * h * h / 3.0, h * h / 2.0, h * h / 2.0, h;
    const Eigen::Matrix2d l = (q_ * axis_cov).llt().matrixL();
    for (int axis = 0; axis < 3; ++axis) {
      const Eigen::Vector2d w = l * Eigen::Vector2d(normal_(rng_), normal_(rng_));
      x[axis] += w[0];
      x[axis + 3] += w[1];
    }
  }
  Eigen::Vector3d measurement_noise() { return r_chol_ * Eigen::Vector3d(normal_(rng_), normal_(rng_), normal_(rng_)); }
  double uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng_); }

 private:
  double q_;
  Eigen::Matrix3d r_chol_;
  std::mt19937 rng_;
  std::normal_distribution<double> normal_;
};

struct NeesResult {
  double mean_final = 0.0;
  double mean_early = 0.0;  // the first prediction with 3 measurements
  int runs = 0;
};

NeesResult run_throws(int throws, double q_world, double q_filter, std::uint32_t seed) {
  const Eigen::Matrix3d rotation =
      Eigen::AngleAxisd(0.4, Eigen::Vector3d(0.3, 1.0, 0.2).normalized()).toRotationMatrix();
  const Eigen::Matrix3d r = rotation * Eigen::Vector3d(4e-6, 4e-6, 3.6e-5).asDiagonal() * rotation.transpose();
  World world(q_world, r, seed);
  TrackerConfig config;
  config.accel_noise_q = q_filter;
  config.measurement_floor_m = 0.0;

  NeesResult result;
  for (int run = 0; run < throws; ++run) {
    State6 truth;
    truth << world.uniform(-0.2, 0.2), world.uniform(-0.1, 0.3), world.uniform(2.2, 2.6),
        world.uniform(-0.5, 0.5), world.uniform(0.8, 1.8), world.uniform(-8.0, -5.0);
    TrajectoryManager manager(config);
    std::optional<TrackPrediction> final_prediction;
    std::optional<TrackPrediction> early_prediction;
    std::int64_t t_ns = 0;
    while (truth[2] > 0.5) {
      const Measurement3d m{truth.head<3>() + world.measurement_noise(), r, t_ns};
      for (const TrackPrediction& p : manager.process(t_ns, {&m, 1})) {
        if (p.track_id != 1) continue;
        final_prediction = p;
        if (p.measurements == 3) early_prediction = p;
      }
      world.fly(truth, 1e-9 * static_cast<double>(kStepNs));
      t_ns += kStepNs;
    }
    // The true crossing: fly on in small steps, interpolate in the last one.
    State6 before = truth;
    const double substep = 2e-4;
    while (truth[2] > 0.0) {
      before = truth;
      world.fly(truth, substep);
    }
    const double f = before[2] / (before[2] - truth[2]);
    const Eigen::Vector2d true_hit = before.head<2>() + f * (truth.head<2>() - before.head<2>());
    if (!final_prediction || !early_prediction) continue;
    auto nees = [&](const TrackPrediction& p) {
      const Eigen::Vector2d e = p.hit.xy - true_hit;
      return e.dot(p.hit.covariance.ldlt().solve(e));
    };
    result.mean_final += nees(*final_prediction);
    result.mean_early += nees(*early_prediction);
    ++result.runs;
  }
  result.mean_final /= result.runs;
  result.mean_early /= result.runs;
  return result;
}

TEST(HitCovariance, NeesIsNearTwoWhenTheWorldMatchesTheModel) {
  const NeesResult r = run_throws(500, 1.0, 1.0, 2024);
  EXPECT_GE(r.runs, 495);
  EXPECT_GT(r.mean_final, 1.6);
  EXPECT_LT(r.mean_final, 2.4);
  // Right after the two-point start the estimate leans on the initial covariance.
  EXPECT_GT(r.mean_early, 1.6);
  EXPECT_LT(r.mean_early, 2.4);
}

TEST(HitCovariance, NeesDetectsAnOverconfidentFilter) {
  // The same world with a filter that believes in 25x less process noise must show it.
  const NeesResult r = run_throws(300, 1.0, 0.04, 7);
  EXPECT_GT(r.mean_final, 3.0);
}

}  // namespace
}  // namespace dartcatch::rt
