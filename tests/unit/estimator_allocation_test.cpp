// process() runs in the per-frame loop: after construction it must never touch the heap.
// The global allocation functions are replaced in this executable to count every allocation.
#include <gtest/gtest.h>

#include "allocation_counter.hpp"

#include <vector>

#include "dartcatch/rt/estimator/trajectory_manager.hpp"
#include "dartcatch/rt/estimator/triangulation.hpp"
#include "dartcatch/rt/estimator/view_measurement.hpp"


namespace dartcatch::rt {
namespace {

constexpr std::int64_t kStepNs = 20'000'000;

// A camera looking down +z from (x, 0, 0): two of them make a parallel stereo pair.
CameraModel parallel_camera(double x) {
  CameraCalibration c;
  c.image_width = 656;
  c.image_height = 490;
  c.camera_matrix << 700.0, 0.0, 328.0, 0.0, 700.0, 245.0, 0.0, 0.0, 1.0;
  c.distortion = {-0.2, 0.0, 0.0, 0.0, 0.0};
  c.translation = Eigen::Vector3d(x, 0.0, 0.0);
  return CameraModel(c);
}

// Point p of step k (time t): p < 3 one of three darts, the rest static clutter.
Eigen::Vector3d dart_or_clutter(int p, int k, double t) {
  return p < 3 ? Eigen::Vector3d(-0.3 + 0.3 * p - 0.2 * t, 0.1 + 1.2 * t - 0.5 * kGravity * t * t, 2.5 - 6.0 * t)
               : Eigen::Vector3d(-0.5 + 0.05 * p, 0.3 + 0.01 * k, 1.5);
}

TEST(EstimatorAllocation, CountingWorks) {
  const long before = test::allocation_count();
  auto* v = new std::vector<int>(100);
  delete v;
  EXPECT_GE(test::allocation_count() - before, 2);  // guards the test below against a dead counter
}

TEST(EstimatorAllocation, ProcessAllocatesNothing) {
  TrackerConfig config;
  config.max_silence_ns = 1'000'000'000;  // keep many trajectories alive: all paths busy
  TrajectoryManager manager(config);
  // Prepared before counting: three darts, static clutter, and more points than the cap.
  std::vector<std::vector<Measurement3d>> steps;
  for (int k = 0; k < 30; ++k) {
    const double t = 0.02 * k;
    const std::int64_t t_ns = k * kStepNs;
    std::vector<Measurement3d> ms;
    for (int dart = 0; dart < 3; ++dart) {
      const double x = -0.6 + 0.6 * dart;
      ms.push_back({{x - 0.2 * t, 0.1 + 1.2 * t - 0.5 * kGravity * t * t, 2.5 - 6.0 * t},
                    1e-5 * Eigen::Matrix3d::Identity(), t_ns});
    }
    for (int c = 0; c < (k % 5 == 0 ? 20 : 3); ++c) {
      ms.push_back({{-1.0 + 0.1 * c, 1.0 + 0.03 * k, 1.5 + 0.05 * (k % 3)}, 1e-5 * Eigen::Matrix3d::Identity(), t_ns});
    }
    steps.push_back(ms);
  }
  long predictions = 0;
  const long before = test::allocation_count();
  for (std::size_t k = 0; k < steps.size(); ++k) {
    predictions += static_cast<long>(manager.process(static_cast<std::int64_t>(k) * kStepNs, steps[k]).size());
  }
  const long allocations = test::allocation_count() - before;
  EXPECT_EQ(allocations, 0);
  EXPECT_GT(predictions, 0);
  EXPECT_GT(manager.measurements_ignored(), 0u);
  EXPECT_GT(manager.trajectories_started(), kMaxTrajectories);  // the overflow path ran too
}

// The per-camera model's step: views of two cameras, seeds, clutter, more than the caps.
TEST(EstimatorAllocation, ProcessViewsAllocatesNothing) {
  const CameraModel a = parallel_camera(0.45);
  const CameraModel b = parallel_camera(-0.45);
  const CameraModel* cams[2] = {&a, &b};
  std::vector<std::vector<ViewMeasurement>> views;
  std::vector<std::vector<SeedPoint>> seeds;
  for (int k = 0; k < 30; ++k) {
    const double t = 0.02 * k;
    const std::int64_t t_ns = k * kStepNs;
    std::vector<ViewMeasurement> vs;
    std::vector<SeedPoint> ss;
    const int clutter = k % 5 == 0 ? 20 : 2;
    for (int cam = 0; cam < 2; ++cam) {
      for (int p = 0; p < 3 + clutter; ++p) {
        const Eigen::Vector3d x = dart_or_clutter(p, k, t);
        const auto pixel = cams[cam]->project(x);
        auto m = make_view_measurement(*cams[cam], cam, *pixel, Eigen::Matrix2d::Identity(), t_ns + cam * 20'000);
        // An image axis along the flight for the centre-of-mass model (every other view).
        if (p % 2 == 0) {
          m->axis = *make_axis_view(*cams[cam], cam, *pixel, 0.3 + 0.1 * cam, 0.05);
          m->has_axis = true;
        }
        vs.push_back(*m);
      }
    }
    const int per_camera = static_cast<int>(vs.size()) / 2;
    for (int p = 0; p < per_camera; ++p) {
      const Eigen::Vector3d x = dart_or_clutter(p, k, t);
      ss.push_back({{x, 1e-5 * Eigen::Matrix3d::Identity(), t_ns + 10'000}, p, per_camera + p});
    }
    views.push_back(vs);
    seeds.push_back(ss);
  }
  enum class Model { per_camera, centre_of_mass, swing };
  for (const Model model : {Model::per_camera, Model::centre_of_mass, Model::swing}) {
    TrackerConfig config;
    config.max_silence_ns = 1'000'000'000;
    config.track_centre_of_mass = model == Model::centre_of_mass;
    config.track_swing = model == Model::swing;
    TrajectoryManager manager(config);
    long predictions = 0;
    const long before = test::allocation_count();
    for (std::size_t k = 0; k < views.size(); ++k) {
      predictions +=
          static_cast<long>(manager.process_views(static_cast<std::int64_t>(k) * kStepNs, views[k], seeds[k]).size());
    }
    EXPECT_EQ(test::allocation_count() - before, 0) << "model " << static_cast<int>(model);
    EXPECT_GT(predictions, 0) << "model " << static_cast<int>(model);
    EXPECT_GT(manager.measurements_ignored(), 0u);
    EXPECT_GT(manager.trajectories_started(), kMaxTrajectories);
  }
}

TEST(EstimatorAllocation, TriangulateAllocatesNothing) {
  const CameraModel a = parallel_camera(0.45);
  const CameraModel b = parallel_camera(-0.45);
  const long before = test::allocation_count();
  const auto t = triangulate(a, {400.0, 250.0}, Eigen::Matrix2d::Identity(), b, {250.0, 250.0},
                             Eigen::Matrix2d::Identity());
  EXPECT_EQ(test::allocation_count() - before, 0);
  EXPECT_TRUE(t.has_value());
}

}  // namespace
}  // namespace dartcatch::rt
