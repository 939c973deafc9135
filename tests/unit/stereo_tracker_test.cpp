// StereoTracker end to end on candidates (no images): both measurement models track a clean
// throw; the per-camera model uses a frame whose partner is missing and a third camera; its
// process() allocates nothing. Cameras are made here, as in estimator_views_test.
#include <gtest/gtest.h>

#include "allocation_counter.hpp"

#include <vector>

#include <Eigen/Geometry>

#include "dartcatch/rt/stereo_tracker.hpp"

namespace dartcatch::rt {
namespace {

constexpr std::int64_t kStepNs = 20'000'000;

CameraModel camera_at(const Eigen::Vector3d& centre, const Eigen::Vector3d& target) {
  CameraCalibration c;
  c.image_width = 656;
  c.image_height = 490;
  c.camera_matrix << 700.0, 0.0, 330.0, 0.0, 702.0, 243.0, 0.0, 0.0, 1.0;
  c.distortion = {-0.2, 0.1, 0.001, -0.0005, 0.0};
  const Eigen::Vector3d z = (target - centre).normalized();
  const Eigen::Vector3d down(0.0, -1.0, 0.0);
  const Eigen::Vector3d y = (down - down.dot(z) * z).normalized();
  c.rotation.row(0) = y.cross(z).transpose();
  c.rotation.row(1) = y.transpose();
  c.rotation.row(2) = z.transpose();
  c.translation = -c.rotation * centre;
  return CameraModel(c);
}

std::vector<CameraModel> rig() {
  const Eigen::Vector3d look(0.0, 0.12, 1.45);
  return {camera_at({0.45, 0.0, 0.02}, look), camera_at({-0.45, 0.01, 0.02}, look),
          camera_at({0.0, 0.45, 0.02}, look)};
}

Eigen::Vector3d dart_at(double s) {
  return Eigen::Vector3d(0.05 - 0.1 * s, 0.15 + 1.4 * s - 0.5 * kGravity * s * s, 2.4 - 6.0 * s);
}

std::int64_t exposure_ns(int step, int camera) { return step * kStepNs + 15'000 + 20'000 * camera; }

// Candidates of every step for every camera, prepared before anything is counted.
struct Steps {
  std::vector<std::vector<std::vector<Candidate>>> candidates;  // [step][camera]
};

Steps make_steps(const std::vector<CameraModel>& cams, int steps) {
  Steps out;
  for (int k = 0; k < steps; ++k) {
    std::vector<std::vector<Candidate>> per_camera;
    for (std::size_t c = 0; c < cams.size(); ++c) {
      const auto pixel = cams[c].project(dart_at(static_cast<double>(exposure_ns(k, static_cast<int>(c))) * 1e-9));
      Candidate cand;
      cand.x = pixel->x();
      cand.y = pixel->y();
      cand.score = 20;
      cand.pixels = 30;
      cand.cov_xx = cand.cov_yy = 0.04;
      per_camera.push_back({cand});
    }
    out.candidates.push_back(per_camera);
  }
  return out;
}

struct RunResult {
  int predictions = 0;
  TrackPrediction last{};
};

// missing(step, camera): that camera's frame is unusable.
template <typename Missing>
RunResult run(StereoTracker& tracker, const Steps& steps, std::size_t cameras, Missing&& missing) {
  RunResult r;
  std::vector<CameraDetections> per_camera(cameras);
  for (std::size_t k = 0; k < steps.candidates.size(); ++k) {
    for (std::size_t c = 0; c < cameras; ++c) {
      const bool gone = missing(static_cast<int>(k), static_cast<int>(c));
      per_camera[c] = {gone ? std::span<const Candidate>{} : std::span<const Candidate>(steps.candidates[k][c]),
                       exposure_ns(static_cast<int>(k), static_cast<int>(c)), !gone};
    }
    for (const TrackPrediction& p : tracker.process(static_cast<std::int64_t>(k) * kStepNs, per_camera)) {
      ++r.predictions;
      r.last = p;
    }
  }
  return r;
}

double true_hit_error(const TrackPrediction& p) {
  const double s = 2.4 / 6.0;  // z reaches 0
  return (p.hit.xy - dart_at(s).head<2>()).norm();
}

TEST(StereoTracker, ParsesAndNamesTheMeasurementModels) {
  EXPECT_EQ(parse_measurement_model("per-camera"), MeasurementModel::per_camera);
  EXPECT_EQ(parse_measurement_model("viewline-midpoint"), MeasurementModel::viewline_midpoint);
  EXPECT_FALSE(parse_measurement_model("midpoint"));
  EXPECT_EQ(measurement_model_name(MeasurementModel::per_camera), "per-camera");
  EXPECT_EQ(StereoConfig{}.model, MeasurementModel::per_camera);
}

TEST(StereoTracker, BothModelsTrackACleanThrow) {
  const auto cams = rig();
  const Steps steps = make_steps(cams, 16);
  for (const MeasurementModel model : {MeasurementModel::viewline_midpoint, MeasurementModel::per_camera}) {
    StereoConfig config;
    config.model = model;
    config.tracker.tip_lead_m = 0.0;
    StereoTracker tracker({cams[0], cams[1]}, config);
    const RunResult r = run(tracker, steps, 2, [](int, int) { return false; });
    EXPECT_EQ(r.predictions, 15) << measurement_model_name(model);
    EXPECT_EQ(tracker.trajectories().trajectories_started(), 1u) << measurement_model_name(model);
    EXPECT_LT(true_hit_error(r.last), 0.003) << measurement_model_name(model);
  }
}

// Camera 1 misses every other frame from step 4: Approach 1 gets nothing from those triggers,
// the per-camera model still updates from camera 0.
TEST(StereoTracker, PerCameraModelUsesAFrameWithoutItsPartner) {
  const auto cams = rig();
  const Steps steps = make_steps(cams, 16);
  auto missing = [](int k, int c) { return c == 1 && k >= 4 && k % 2 == 0; };
  StereoConfig midpoint;
  midpoint.model = MeasurementModel::viewline_midpoint;
  StereoTracker a({cams[0], cams[1]}, midpoint);
  StereoTracker b({cams[0], cams[1]}, StereoConfig{});
  const RunResult ra = run(a, steps, 2, missing);
  const RunResult rb = run(b, steps, 2, missing);
  EXPECT_EQ(ra.predictions, 9);
  EXPECT_EQ(rb.predictions, 15);
  EXPECT_EQ(rb.last.measurements, 16);
  EXPECT_EQ(ra.last.measurements, 10);
  EXPECT_GT(b.stats().view_measurements, a.stats().view_measurements);
}

// A third camera's views update too: the hit covariance shrinks.
TEST(StereoTracker, PerCameraModelUsesAThirdCamera) {
  const auto cams = rig();
  const Steps steps = make_steps(cams, 16);
  StereoConfig config;
  config.tracker.floor_adapt_gain = 0.0;  // the same fixed floor for both, so only the views differ
  StereoTracker two({cams[0], cams[1]}, config);
  StereoTracker three(cams, config);
  const RunResult r2 = run(two, steps, 2, [](int, int) { return false; });
  const RunResult r3 = run(three, steps, 3, [](int, int) { return false; });
  EXPECT_EQ(three.stats().view_measurements, 48u);
  EXPECT_EQ(r3.predictions, 15);
  EXPECT_LT(r3.last.hit.covariance.trace(), r2.last.hit.covariance.trace());
  EXPECT_LT(true_hit_error(r3.last), 0.003);
}

TEST(StereoTracker, PerCameraProcessAllocatesNothing) {
  const auto cams = rig();
  const Steps steps = make_steps(cams, 16);
  StereoTracker tracker(cams, StereoConfig{});
  std::vector<CameraDetections> per_camera(3);
  const long before = test::allocation_count();
  int predictions = 0;
  for (std::size_t k = 0; k < steps.candidates.size(); ++k) {
    for (std::size_t c = 0; c < 3; ++c) {
      per_camera[c] = {steps.candidates[k][c], exposure_ns(static_cast<int>(k), static_cast<int>(c)), true};
    }
    predictions += static_cast<int>(tracker.process(static_cast<std::int64_t>(k) * kStepNs, per_camera).size());
  }
  EXPECT_EQ(test::allocation_count() - before, 0);
  EXPECT_GT(predictions, 0);
}

}  // namespace
}  // namespace dartcatch::rt
