// StereoTracker end to end on candidates (no images): both measurement models track a clean
// throw; the per-camera model uses a frame whose partner is missing and a third camera; its
// process() allocates nothing. Cameras are made here, as in estimator_views_test.
#include <gtest/gtest.h>

#include "allocation_counter.hpp"

#include <cmath>
#include <cstdio>
#include <vector>

#include <Eigen/Geometry>

#include "dartcatch/rt/stereo_tracker.hpp"
#include "test_rig.hpp"

namespace dartcatch::rt {
namespace {

std::vector<CameraModel> rig() { return test::three_camera_rig(false); }

constexpr std::int64_t kStepNs = 20'000'000;

Eigen::Vector3d dart_at(double s) {
  return Eigen::Vector3d(0.05 - 0.1 * s, 0.15 + 1.4 * s - 0.5 * kGravity * s * s, 2.4 - 6.0 * s);
}

std::int64_t exposure_ns(int step, int camera) { return step * kStepNs + 15'000 + 20'000 * camera; }

// Candidates of every step for every camera, prepared before anything is counted.
struct Steps {
  std::vector<std::vector<std::vector<Candidate>>> candidates;  // [step][camera]
};

// A clean detection at a pixel (0.2 px sigma).
Candidate candidate_at(const Eigen::Vector2d& pixel) {
  Candidate cand;
  cand.x = pixel.x();
  cand.y = pixel.y();
  cand.score = 20;
  cand.pixels = 30;
  cand.cov_xx = cand.cov_yy = 0.04;
  return cand;
}

Steps make_steps(const std::vector<CameraModel>& cams, int steps) {
  Steps out;
  for (int k = 0; k < steps; ++k) {
    std::vector<std::vector<Candidate>> per_camera;
    for (std::size_t c = 0; c < cams.size(); ++c) {
      const auto pixel = cams[c].project(dart_at(static_cast<double>(exposure_ns(k, static_cast<int>(c))) * 1e-9));
      per_camera.push_back({candidate_at(*pixel)});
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
  EXPECT_EQ(parse_measurement_model("per-camera-com"), MeasurementModel::per_camera_com);
  EXPECT_EQ(measurement_model_name(MeasurementModel::per_camera_com), "per-camera-com");
  EXPECT_EQ(parse_measurement_model("per-camera-swing"), MeasurementModel::per_camera_swing);
  EXPECT_EQ(measurement_model_name(MeasurementModel::per_camera_swing), "per-camera-swing");
  EXPECT_EQ(StereoConfig{}.model, MeasurementModel::per_camera_swing);
}

TEST(StereoTracker, BothModelsTrackACleanThrow) {
  const auto cams = rig();
  const Steps steps = make_steps(cams, 16);
  for (const MeasurementModel model : {MeasurementModel::viewline_midpoint, MeasurementModel::per_camera,
                                      MeasurementModel::per_camera_swing}) {
    StereoConfig config;
    config.model = model;
    config.tracker.tip_lead_m = 0.0;
    config.tracker.com_to_tip_m = 0.0;
    config.tracker.com_to_flight_m = 0.0;  // the synthetic dart is a point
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

// A wobbling dart: the centre of mass follows dart_at(), the axis swings about the flight
// direction by up to 30 degrees (decaying, 12 Hz, an elliptic cone as the simulator's), and each
// camera sees the flight centre 85 mm behind the centre of mass, with the axis' image angle.
Eigen::Vector3d wobbling_axis(double s) {
  const double g = kGravity;
  const Eigen::Vector3d v = Eigen::Vector3d(-0.1, 1.4 - g * s, -6.0).normalized();
  const Eigen::Vector3d u1 = (Eigen::Vector3d::UnitX() - v.x() * v).normalized();
  const Eigen::Vector3d u2 = v.cross(u1);
  const double envelope = 0.52 * std::exp(-s / 0.25), w = 2.0 * 3.14159265358979 * 12.0 * s;
  return (v + std::tan(envelope * std::sin(w + 0.4)) * u2 - std::tan(0.7 * envelope * std::sin(w + 1.9)) * u1)
      .normalized();
}

Steps make_wobbling_steps(const std::vector<CameraModel>& cams, int steps) {
  Steps out;
  for (int k = 0; k < steps; ++k) {
    std::vector<std::vector<Candidate>> per_camera;
    for (std::size_t c = 0; c < cams.size(); ++c) {
      const double s = static_cast<double>(exposure_ns(k, static_cast<int>(c))) * 1e-9;
      const Eigen::Vector3d axis = wobbling_axis(s);
      const Eigen::Vector3d flight = dart_at(s) - 0.085 * axis;
      const auto pixel = cams[c].project(flight);
      const Eigen::Vector2d along = *cams[c].project(flight + 1e-5 * axis) - *cams[c].project(flight - 1e-5 * axis);
      Candidate cand = candidate_at(*pixel);
      cand.axis_angle = std::atan2(along.y(), along.x());
      cand.axis_sigma = 0.02;
      per_camera.push_back({cand});
    }
    out.candidates.push_back(per_camera);
  }
  return out;
}

// Where the tip crosses the board (bisection on the tip's z).
Eigen::Vector2d true_tip_hit() {
  auto tip = [](double s) -> Eigen::Vector3d { return dart_at(s) + 0.055 * wobbling_axis(s); };
  double lo = 0.2, hi = 0.5;
  for (int i = 0; i < 100; ++i) {
    const double mid = 0.5 * (lo + hi);
    (tip(mid).z() > 0.0 ? lo : hi) = mid;
  }
  return tip(lo).head<2>();
}

TEST(StereoTracker, CentreOfMassModelTracksAWobblingDartBetterThanTheFlight) {
  const auto cams = rig();
  const Steps steps = make_wobbling_steps(cams, 16);
  const Eigen::Vector2d truth = true_tip_hit();
  for (const std::size_t n : {std::size_t{2}, std::size_t{3}}) {
    const std::vector<CameraModel> used(cams.begin(), cams.begin() + static_cast<std::ptrdiff_t>(n));
    StereoConfig flight_config, com_config;
    flight_config.model = MeasurementModel::per_camera;
    com_config.model = MeasurementModel::per_camera_com;
    StereoTracker flight(used, flight_config), com(used, com_config);
    const RunResult rf = run(flight, steps, n, [](int, int) { return false; });
    const RunResult rc = run(com, steps, n, [](int, int) { return false; });
    ASSERT_GT(rc.predictions, 10) << n << " cameras";
    const double ef = (rf.last.hit.xy - truth).norm(), ec = (rc.last.hit.xy - truth).norm();
    std::printf("[com] %zu cameras: last hit error flight model %.2f mm, centre-of-mass model %.2f mm (%.2f mm from "
                "the centre of mass' crossing)\n",
                n, 1e3 * ef, 1e3 * ec, 1e3 * true_hit_error(rc.last));
    // The centre of mass is ballistic, so its crossing is found; the tip's swing at impact (here
    // 55 mm x 6 degrees) is averaged out, and the rest of the error is that swing.
    EXPECT_LT(true_hit_error(rc.last), 0.001) << n << " cameras";
    EXPECT_LT(ec, 0.5 * ef) << n << " cameras";
    EXPECT_EQ(com.trajectories().trajectories_started(), 1u);
  }
}

TEST(StereoTracker, CentreOfMassModelHitsASteadyDartsTip) {
  // No wobble: the axis is the flight direction, the flight centre 85 mm behind the centre of mass.
  const auto cams = rig();
  Steps steps = make_steps(cams, 16);
  for (std::size_t k = 0; k < steps.candidates.size(); ++k)
    for (std::size_t c = 0; c < 2; ++c) {
      const double s = static_cast<double>(exposure_ns(static_cast<int>(k), static_cast<int>(c))) * 1e-9;
      const Eigen::Vector3d v = Eigen::Vector3d(-0.1, 1.4 - kGravity * s, -6.0).normalized();
      const Eigen::Vector3d flight = dart_at(s) - 0.085 * v;
      const auto pixel = cams[c].project(flight);
      const Eigen::Vector2d along = *cams[c].project(flight + 1e-5 * v) - *cams[c].project(flight - 1e-5 * v);
      Candidate& cand = steps.candidates[k][c][0];
      cand.x = pixel->x();
      cand.y = pixel->y();
      cand.axis_angle = std::atan2(along.y(), along.x());
      cand.axis_sigma = 0.02;
    }
  StereoConfig config;
  config.model = MeasurementModel::per_camera_com;
  StereoTracker tracker({cams[0], cams[1]}, config);
  const RunResult r = run(tracker, steps, 2, [](int, int) { return false; });
  EXPECT_EQ(r.predictions, 15);
  EXPECT_LT(true_hit_error(r.last), 0.003);
  // The impact is the tip's: the centre of mass' crossing less 55 mm at the dart's speed.
  const double s_com = 2.4 / 6.0;
  const double speed = Eigen::Vector3d(-0.1, 1.4 - kGravity * s_com, -6.0).norm();
  EXPECT_NEAR(static_cast<double>(r.last.hit.t_impact_ns) * 1e-9, s_com - 0.055 / speed, 1e-3);
}

TEST(StereoTracker, PerCameraProcessAllocatesNothing) {
  const auto cams = rig();
  const Steps steps = make_wobbling_steps(cams, 16);
  for (const MeasurementModel model : {MeasurementModel::per_camera, MeasurementModel::per_camera_com}) {
    StereoConfig config;
    config.model = model;
    StereoTracker tracker(cams, config);
    std::vector<CameraDetections> per_camera(3);
    const long before = test::allocation_count();
    int predictions = 0;
    for (std::size_t k = 0; k < steps.candidates.size(); ++k) {
      for (std::size_t c = 0; c < 3; ++c) {
        per_camera[c] = {steps.candidates[k][c], exposure_ns(static_cast<int>(k), static_cast<int>(c)), true};
      }
      predictions += static_cast<int>(tracker.process(static_cast<std::int64_t>(k) * kStepNs, per_camera).size());
    }
    EXPECT_EQ(test::allocation_count() - before, 0) << measurement_model_name(model);
    EXPECT_GT(predictions, 0) << measurement_model_name(model);
  }
}

}  // namespace
}  // namespace dartcatch::rt
