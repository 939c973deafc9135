// The ROI predictor on the simulator's rig and a real throw: full frames while searching, a
// fixed-size window holding the dart's next projected position once a trajectory exists, and
// back to full frames when a camera loses the dart.
#include <gtest/gtest.h>

#include "dartcatch/drivers/sim/scene.hpp"
#include "dartcatch/rt/pipeline/roi_predictor.hpp"

namespace dartcatch::rt {
namespace {

struct Throwing {
  sim::SceneConfig scene;
  sim::DartGeometry geometry;
  std::vector<CameraModel> cameras;
  sim::Throw dart;
  Throwing() {
    scene.throws = 1;
    scene.seed = 77;
    for (const CameraCalibration& c : sim::default_rig(scene)) cameras.emplace_back(c);
    dart = sim::generate_throws(scene, geometry).front();
  }
  Eigen::Vector3d flight(std::int64_t t) const { return sim::dart_pose(dart, t).tail(geometry); }
  Measurement3d measurement(std::int64_t t) const {
    Measurement3d m;
    m.position = flight(t);
    m.covariance = Eigen::Matrix3d::Identity() * 1e-6;
    m.t_ns = t;
    return m;
  }
};

constexpr std::int64_t kPeriod = 10'000'000;

TEST(RoiPredictor, SearchesFullFramesUntilATrajectoryExistsThenWindowsTheNextPosition) {
  Throwing cell;
  RoiConfig config;
  RoiPredictor roi(config, cell.cameras);
  TrajectoryManager trajectories(TrackerConfig{});
  std::array<RoiObservation, 2> seen{};
  const std::int64_t t0 = cell.dart.release_ns + 50'000'000;

  auto windows = roi.update(trajectories, seen, t0);
  ASSERT_EQ(windows.size(), 2u);
  EXPECT_EQ(windows[0], roi.full_frame(0));
  EXPECT_FALSE(roi.windowed(0));

  int windowed_after = -1;
  for (int k = 0; k < 6; ++k) {
    const std::int64_t t = t0 + k * kPeriod;
    const Measurement3d m = cell.measurement(t);
    trajectories.process(t, {&m, 1});
    seen = {RoiObservation{true, roi.windowed(0), true}, RoiObservation{true, roi.windowed(1), true}};
    windows = roi.update(trajectories, seen, t + kPeriod);
    if (windowed_after < 0 && roi.windowed(0) && roi.windowed(1)) windowed_after = k + 1;
    if (!roi.windowed(0)) continue;
    for (int c = 0; c < 2; ++c) {
      const SensorWindow& w = windows[static_cast<std::size_t>(c)];
      EXPECT_EQ(w.width, config.width);
      EXPECT_EQ(w.height, config.height);
      EXPECT_EQ(w.x % 2, 0);
      EXPECT_EQ(w.y % 2, 0);
      EXPECT_GE(w.x, 0);
      EXPECT_LE(w.x + w.width, roi.full_frame(c).width);
      const auto next = cell.cameras[static_cast<std::size_t>(c)].project(cell.flight(t + kPeriod));
      ASSERT_TRUE(next);
      if (cell.cameras[static_cast<std::size_t>(c)].in_image(*next, 40.0)) {
        EXPECT_GE(next->x(), w.x + 10) << "camera " << c << " frame " << k;
        EXPECT_LE(next->x(), w.x + w.width - 10);
        EXPECT_GE(next->y(), w.y + 10);
        EXPECT_LE(next->y(), w.y + w.height - 10);
      }
    }
  }
  EXPECT_EQ(windowed_after, 2) << "two measurements start a trajectory; its next frame is a window";
}

TEST(RoiPredictor, ACameraThatLosesTheDartSearchesTheFullFrameAgain) {
  Throwing cell;
  RoiConfig config;
  config.lost_after_frames = 2;
  RoiPredictor roi(config, cell.cameras);
  TrajectoryManager trajectories(TrackerConfig{});
  const std::int64_t t0 = cell.dart.release_ns + 50'000'000;
  std::array<RoiObservation, 2> seen{RoiObservation{true, false, true}, RoiObservation{true, false, true}};
  for (int k = 0; k < 3; ++k) {
    const Measurement3d m = cell.measurement(t0 + k * kPeriod);
    trajectories.process(m.t_ns, {&m, 1});
    roi.update(trajectories, seen, m.t_ns + kPeriod);
  }
  ASSERT_TRUE(roi.windowed(1));
  // The trajectory goes on being measured (camera 0 still sees the dart), step by step.
  auto step = [&](int k, RoiObservation camera1) {
    const Measurement3d m = cell.measurement(t0 + k * kPeriod);
    trajectories.process(m.t_ns, {&m, 1});
    seen = {RoiObservation{true, true, true}, camera1};
    roi.update(trajectories, seen, m.t_ns + kPeriod);
  };
  // Camera 1 sees nothing in two windows in a row: it searches again; camera 0 keeps its window.
  step(3, RoiObservation{true, true, false});
  EXPECT_TRUE(roi.windowed(1)) << "one miss is not yet lost";
  step(4, RoiObservation{true, true, false});
  EXPECT_TRUE(roi.windowed(0));
  EXPECT_FALSE(roi.windowed(1));
  // A full frame without the dart keeps it searching; one with the dart windows again.
  step(5, RoiObservation{true, false, false});
  EXPECT_FALSE(roi.windowed(1));
  step(6, RoiObservation{true, false, true});
  EXPECT_TRUE(roi.windowed(1));
}

TEST(RoiPredictor, DisabledOrTooUncertainMeansFullFrames) {
  Throwing cell;
  TrajectoryManager trajectories(TrackerConfig{});
  const std::int64_t t0 = cell.dart.release_ns + 50'000'000;
  for (int k = 0; k < 3; ++k) {
    const Measurement3d m = cell.measurement(t0 + k * kPeriod);
    trajectories.process(m.t_ns, {&m, 1});
  }
  std::array<RoiObservation, 2> seen{RoiObservation{true, false, true}, RoiObservation{true, false, true}};
  RoiConfig off;
  off.enabled = false;
  RoiPredictor disabled(off, cell.cameras);
  disabled.update(trajectories, seen, t0 + 3 * kPeriod);
  EXPECT_FALSE(disabled.windowed(0));

  RoiConfig tiny;
  tiny.width = 16;
  tiny.height = 16;  // cannot hold the dart plus its margin
  RoiPredictor small(tiny, cell.cameras);
  small.update(trajectories, seen, t0 + 3 * kPeriod);
  EXPECT_FALSE(small.windowed(0));

  RoiPredictor far_ahead(RoiConfig{}, cell.cameras);
  // Two seconds ahead the prediction's uncertainty (and the dart) are far beyond any window.
  far_ahead.update(trajectories, seen, t0 + 2'000'000'000);
  EXPECT_FALSE(far_ahead.windowed(0));
}

}  // namespace
}  // namespace dartcatch::rt
