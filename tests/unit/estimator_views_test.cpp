// The per-camera measurement model (Approach 2): plane constraints of one camera's detection,
// filter updates through them, the prior-free start from views, and the trajectory manager's
// per-camera step. Cameras are made here (no simulator): a rig like the cell's, two beside the
// board and one above, each looking toward the thrower, with lens distortion.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <random>
#include <vector>

#include "dartcatch/rt/estimator/trajectory_manager.hpp"
#include "dartcatch/rt/estimator/view_initialiser.hpp"
#include "dartcatch/rt/estimator/view_measurement.hpp"
#include "test_rig.hpp"

namespace dartcatch::rt {
namespace {

std::vector<CameraModel> rig() { return test::three_camera_rig(true); }

constexpr std::int64_t kStepNs = 20'000'000;

// A throw from 2.4 m toward the board at about 6 m/s.
State6 true_start() {
  State6 x;
  x << 0.05, 0.15, 2.4, -0.1, 1.4, -6.0;
  return x;
}

State6 true_state_at(double s) {
  return transition_matrix(s) * true_start() + gravity_input(s);
}

// Exposure delays per camera, as the cell's cameras differ (15 and 35 µs, a third later).
std::int64_t exposure_ns(int step, int camera) { return step * kStepNs + 15'000 + 20'000 * camera; }

ViewMeasurement view_of(const std::vector<CameraModel>& cams, int camera, std::int64_t t_ns, double sigma_px,
                        Eigen::Vector2d noise_px = Eigen::Vector2d::Zero()) {
  const Eigen::Vector3d p = true_state_at(static_cast<double>(t_ns) * 1e-9).head<3>();
  const auto pixel = cams[static_cast<std::size_t>(camera)].project(p);
  EXPECT_TRUE(pixel.has_value());
  const auto m = make_view_measurement(cams[static_cast<std::size_t>(camera)], camera, *pixel + noise_px,
                                       sigma_px * sigma_px * Eigen::Matrix2d::Identity(), t_ns);
  EXPECT_TRUE(m.has_value());
  return *m;
}

TEST(ViewMeasurement, PointsOnTheViewlineSatisfyBothPlanes) {
  const auto cams = rig();
  for (int camera = 0; camera < 3; ++camera) {
    const ViewMeasurement m = view_of(cams, camera, 0, 0.5);
    const Eigen::Vector3d p = true_start().head<3>();
    EXPECT_LT(view_residual(m, p).norm(), 1e-10);
    // Anywhere along the viewline, too: the planes contain it.
    const Eigen::Vector3d c = cams[static_cast<std::size_t>(camera)].centre();
    EXPECT_LT(view_residual(m, c + 0.3 * (p - c)).norm(), 1e-10);
    // Off the line the residual is not zero.
    EXPECT_GT(view_residual(m, p + Eigen::Vector3d(0.01, 0.0, 0.0)).norm(), 1e-4);
  }
}

// The constraint noise is the pixel noise through the lens and the depth: a pixel error δ moves
// the residual of the true point by depth·J⁻¹δ, so its covariance is depth²·J⁻¹ΣJ⁻ᵀ.
TEST(ViewMeasurement, NoiseMatchesAMonteCarloOfPixelErrors) {
  const auto cams = rig();
  const Eigen::Vector3d p = true_start().head<3>();
  const auto pixel = cams[0].project(p);
  ASSERT_TRUE(pixel);
  Eigen::Matrix2d pixel_cov;
  pixel_cov << 0.5, 0.1, 0.1, 0.3;
  const Eigen::Matrix2d l = pixel_cov.llt().matrixL();
  std::mt19937 rng(7);
  std::normal_distribution<double> normal;
  Eigen::Matrix2d sample = Eigen::Matrix2d::Zero();
  constexpr int kSamples = 20000;
  Eigen::Matrix2d predicted = Eigen::Matrix2d::Zero();
  for (int i = 0; i < kSamples; ++i) {
    const Eigen::Vector2d d = l * Eigen::Vector2d(normal(rng), normal(rng));
    const auto m = make_view_measurement(cams[0], 0, *pixel + d, pixel_cov, 0);
    ASSERT_TRUE(m);
    const Eigen::Vector2d r = view_residual(*m, p);
    sample += r * r.transpose() / kSamples;
    if (i == 0) predicted = view_noise(*m, p, 0.0);
  }
  // Whitened sample covariance close to the identity.
  const Eigen::Matrix2d w = predicted.llt().matrixL().solve(Eigen::Matrix2d::Identity());
  const Eigen::Vector2d eig = Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(w * sample * w.transpose()).eigenvalues();
  EXPECT_GT(eig.minCoeff(), 0.95);
  EXPECT_LT(eig.maxCoeff(), 1.05);
}

TEST(ViewMeasurement, RejectsADegeneratePixelCovariance) {
  const auto cams = rig();
  EXPECT_FALSE(make_view_measurement(cams[0], 0, {300.0, 200.0}, Eigen::Matrix2d::Zero(), 0));
}

// Minimal start: three views (six rows for six unknowns) at three triggers, from two cameras.
// (Two views of one trigger and one later view are degenerate: the velocity along the later
// viewline is then seen only through the cameras' µs exposure offsets.)
TEST(ViewInitialiser, MinimalViewsGiveTheExactState) {
  const auto cams = rig();
  const std::vector<ViewMeasurement> views = {view_of(cams, 0, exposure_ns(0, 0), 0.5),
                                              view_of(cams, 1, exposure_ns(1, 1), 0.5),
                                              view_of(cams, 0, exposure_ns(2, 0), 0.5)};
  const std::int64_t t_ref = exposure_ns(2, 0);
  const auto start = initialise_from_views(views, t_ref, 0.0, 0.0);
  ASSERT_TRUE(start);
  const State6 truth = true_state_at(static_cast<double>(t_ref) * 1e-9);
  EXPECT_LT((start->x.head<3>() - truth.head<3>()).norm(), 1e-9);
  EXPECT_LT((start->x.tail<3>() - truth.tail<3>()).norm(), 1e-7);
  EXPECT_EQ(start->t_ns, t_ref);
  // The covariance is a real one: positive definite, velocity far less certain than position.
  EXPECT_GT(Eigen::SelfAdjointEigenSolver<Cov6>(start->p).eigenvalues().minCoeff(), 0.0);
  EXPECT_GT((start->p.bottomRightCorner<3, 3>().trace()), (start->p.topLeftCorner<3, 3>().trace()));
}

TEST(ViewInitialiser, OneTriggersPairAndOneLaterViewAreDegenerate) {
  const auto cams = rig();
  std::vector<ViewMeasurement> views = {view_of(cams, 0, exposure_ns(0, 0), 0.5),
                                        view_of(cams, 1, exposure_ns(0, 1), 0.5),
                                        view_of(cams, 0, exposure_ns(1, 0), 0.5)};
  const auto start = initialise_from_views(views, exposure_ns(1, 0), 0.0, 0.0);
  // Either refused or, if the µs offsets keep it regular, with a velocity variance that says so.
  if (start) {
    const double velocity_variance = start->p.bottomRightCorner<3, 3>().trace();
    EXPECT_GT(velocity_variance, 1.0);
  }
  // The second pair makes it well posed and exact.
  views.push_back(view_of(cams, 1, exposure_ns(1, 1), 0.5));
  const auto four = initialise_from_views(views, exposure_ns(1, 0), 0.0, 0.0);
  ASSERT_TRUE(four);
  const State6 truth = true_state_at(static_cast<double>(exposure_ns(1, 0)) * 1e-9);
  EXPECT_LT((four->x.head<3>() - truth.head<3>()).norm(), 1e-9);
  EXPECT_LT((four->x.tail<3>() - truth.tail<3>()).norm(), 1e-7);
  const double velocity_variance = four->p.bottomRightCorner<3, 3>().trace();
  EXPECT_LT(velocity_variance, 1.0);
}

TEST(ViewInitialiser, OneCameraAloneNeedsThreeTimes) {
  const auto cams = rig();
  std::vector<ViewMeasurement> views = {view_of(cams, 2, exposure_ns(0, 2), 0.5),
                                        view_of(cams, 2, exposure_ns(1, 2), 0.5)};
  EXPECT_FALSE(initialise_from_views(views, exposure_ns(1, 2), 0.0, 0.0));
  views.push_back(view_of(cams, 2, exposure_ns(2, 2), 0.5));
  const auto start = initialise_from_views(views, exposure_ns(2, 2), 0.0, 0.0);
  ASSERT_TRUE(start);
  const State6 truth = true_state_at(static_cast<double>(exposure_ns(2, 2)) * 1e-9);
  // One camera sees depth only through gravity's curvature: less well conditioned than stereo.
  EXPECT_LT((start->x.head<3>() - truth.head<3>()).norm(), 1e-7);
  EXPECT_LT((start->x.tail<3>() - truth.tail<3>()).norm(), 1e-5);
}

TEST(ViewInitialiser, ViewsAtOneTimeDoNotDetermineTheVelocity) {
  const auto cams = rig();
  const std::vector<ViewMeasurement> views = {view_of(cams, 0, 0, 0.5), view_of(cams, 1, 0, 0.5),
                                              view_of(cams, 2, 0, 0.5)};
  EXPECT_FALSE(initialise_from_views(views, 0, 0.0, 0.0));
}

// Runs a filter from a vague prior over `steps` frames with the given cameras, optionally with
// pixel noise; returns the final filter (at the last view's time).
BallisticFilter run_filter(const std::vector<CameraModel>& cams, const std::vector<int>& cameras, int steps,
                           double sigma_px, std::mt19937* rng) {
  std::normal_distribution<double> normal;
  State6 prior = true_start();
  if (rng != nullptr) {
    for (int i = 0; i < 6; ++i) prior[i] += (i < 3 ? 0.05 : 0.5) * normal(*rng);
  } else {
    prior += (State6() << 0.04, -0.03, 0.05, 0.3, -0.4, 0.5).finished();
  }
  Cov6 p = Cov6::Zero();
  p.topLeftCorner<3, 3>().diagonal().setConstant(0.05 * 0.05);
  p.bottomRightCorner<3, 3>().diagonal().setConstant(0.5 * 0.5);
  BallisticFilter f(prior, p, 0, 1e-12);
  for (int k = 0; k < steps; ++k) {
    for (int camera : cameras) {
      const std::int64_t t = exposure_ns(k, camera);
      Eigen::Vector2d noise = Eigen::Vector2d::Zero();
      if (rng != nullptr) noise = sigma_px * Eigen::Vector2d(normal(*rng), normal(*rng));
      const ViewMeasurement m = view_of(cams, camera, t, sigma_px, noise);
      f.predict_to(t);
      f.update(m.h, m.b, view_noise(m, f.state().head<3>(), 0.0));
    }
  }
  return f;
}

TEST(PerCameraFilter, OneCameraOnNoiseFreeDataConvergesToTheTruth) {
  const auto cams = rig();
  for (int camera = 0; camera < 3; ++camera) {
    const BallisticFilter f = run_filter(cams, {camera}, 15, 0.05, nullptr);
    const State6 truth = true_state_at(static_cast<double>(f.time_ns()) * 1e-9);
    EXPECT_LT((f.state().head<3>() - truth.head<3>()).norm(), 1e-3) << "camera " << camera;
    EXPECT_LT((f.state().tail<3>() - truth.tail<3>()).norm(), 1e-2) << "camera " << camera;
  }
}

// The same throw seen by 1, 2 and 3 cameras: every estimate agrees with the truth within its
// own covariance (mean state NEES over many noisy runs near 6, the state's dimension), and
// each added camera makes the estimate more certain.
TEST(PerCameraFilter, OneTwoAndThreeCamerasAreConsistent) {
  const auto cams = rig();
  const std::vector<std::vector<int>> sets = {{0}, {0, 1}, {0, 1, 2}};
  double previous_trace = 1e9;
  for (const auto& set : sets) {
    std::mt19937 rng(11);
    constexpr int kRuns = 300;
    double nees = 0.0;
    double trace = 0.0;
    for (int run = 0; run < kRuns; ++run) {
      const BallisticFilter f = run_filter(cams, set, 12, 0.4, &rng);
      const State6 e = f.state() - true_state_at(static_cast<double>(f.time_ns()) * 1e-9);
      nees += e.dot(f.covariance().ldlt().solve(e)) / kRuns;
      trace += f.covariance().topLeftCorner<3, 3>().trace() / kRuns;
    }
    std::printf("%zu camera(s): mean state NEES %.2f, position sigma %.2f mm\n", set.size(), nees,
                1e3 * std::sqrt(trace));
    EXPECT_GT(nees, 5.0) << set.size() << " cameras";
    EXPECT_LT(nees, 7.0) << set.size() << " cameras";
    EXPECT_LT(trace, previous_trace);
    previous_trace = trace;
  }
}

// The manager's per-camera step on a clean throw: started from stereo seeds, then every camera
// updates on its own; when camera 1's frame is missing camera 0 still updates the track.
TEST(PerCameraManager, TracksAThrowAndKeepsUpdatingWithoutThePartner) {
  const auto cams = rig();
  TrackerConfig config;
  config.measurement_floor_m = 0.0;
  config.view_accel_noise_q = 1e-9;
  config.floor_min_m = 0.0;
  config.tip_wobble_ratio = 0.0;
  config.tip_lead_m = 0.0;
  TrajectoryManager manager(config);
  int predictions = 0;
  int last_measurements = 0;
  TrackPrediction last{};
  for (int k = 0; k < 15; ++k) {
    const bool partner_missing = k >= 5 && k % 2 == 1;
    std::vector<ViewMeasurement> views = {view_of(cams, 0, exposure_ns(k, 0), 0.3)};
    if (!partner_missing) views.push_back(view_of(cams, 1, exposure_ns(k, 1), 0.3));
    std::vector<SeedPoint> seeds;
    if (!partner_missing) {
      const std::int64_t t = (exposure_ns(k, 0) + exposure_ns(k, 1)) / 2;
      seeds.push_back({{true_state_at(static_cast<double>(t) * 1e-9).head<3>(), 1e-6 * Eigen::Matrix3d::Identity(), t},
                       0, 1});
    }
    const auto out = manager.process_views(k * kStepNs, views, seeds);
    if (k >= 1) {
      ASSERT_EQ(out.size(), 1u) << "step " << k;
      EXPECT_EQ(out[0].measurements, last_measurements + 1) << "step " << k;
      last_measurements = out[0].measurements;
      last = out[0];
      ++predictions;
    } else {
      last_measurements = 1;
    }
  }
  EXPECT_EQ(predictions, 14);
  EXPECT_EQ(manager.trajectories_started(), 1u);
  // Exact model, noise-free views: the hit is the true crossing.
  const State6 x0 = true_start();
  const double tau = x0[2] / -x0[5];
  const Eigen::Vector3d hit = true_state_at(tau).head<3>();
  EXPECT_LT((last.hit.xy - hit.head<2>()).norm(), 1e-4);
}

}  // namespace
}  // namespace dartcatch::rt
