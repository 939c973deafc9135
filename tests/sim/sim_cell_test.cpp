// The cell over time: trigger stream, exposure delays, and a complete scene recording.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <unistd.h>

#include "dartcatch/drivers/recording.hpp"
#include "dartcatch/drivers/sim/cell.hpp"

namespace dartcatch::sim {
namespace {

TEST(SimCell, TriggersAreAJitteredGridCoveringEveryThrow) {
  SceneConfig c;
  c.seed = 3;
  c.throws = 8;
  c.fps = 50.0;
  c.trigger_jitter_ns = 20'000.0;
  const auto throws = generate_throws(c, DartGeometry{});
  const auto triggers = trigger_schedule(c, throws);
  ASSERT_GT(triggers.size(), 50u);
  const double period = 1e9 / c.fps;
  const auto t0 = triggers.front().t_ns;
  EXPECT_NEAR(static_cast<double>(t0), static_cast<double>(throws.front().release_ns) - 1e8, 1e5);
  EXPECT_GE(triggers.back().t_ns, throws.back().impact_ns + 100'000'000 - static_cast<std::int64_t>(period));
  double sum = 0.0, sum2 = 0.0;
  for (std::size_t k = 0; k < triggers.size(); ++k) {
    EXPECT_EQ(triggers[k].seq, static_cast<std::int64_t>(k));
    // Offsets from the nominal grid; the first one is the grid origin plus its own jitter.
    const double offset = static_cast<double>(triggers[k].t_ns - t0) - static_cast<double>(k) * period;
    sum += offset;
    sum2 += offset * offset;
    if (k > 0) {
      EXPECT_NEAR(static_cast<double>(triggers[k].t_ns - triggers[k - 1].t_ns), period, 6.0 * 20'000.0);
    }
  }
  const double n = static_cast<double>(triggers.size());
  const double sd = std::sqrt(sum2 / n - (sum / n) * (sum / n));
  EXPECT_NEAR(sd, c.trigger_jitter_ns, 0.25 * c.trigger_jitter_ns);
  for (const Throw& t : throws) {
    const auto during = std::count_if(triggers.begin(), triggers.end(), [&](const TriggerEvent& e) {
      return e.t_ns >= t.release_ns && e.t_ns <= t.impact_ns;
    });
    EXPECT_GE(during, 12) << "a throw lasts well over 0.25 s";
  }
  const auto again = trigger_schedule(c, throws);
  ASSERT_EQ(again.size(), triggers.size());
  for (std::size_t k = 0; k < triggers.size(); ++k) EXPECT_EQ(again[k].t_ns, triggers[k].t_ns);
  c.trigger_jitter_ns = 0.0;
  const auto exact = trigger_schedule(c, throws);
  EXPECT_NEAR(static_cast<double>(exact[10].t_ns - exact[0].t_ns), 10.0 * period, 1.0);
}

TEST(SimCell, ExposureStartsAfterTheCameraDelayWithSmallJitter) {
  SceneConfig c;
  c.exposure_delay_ns = {15'000.0, 35'000.0};
  for (int cam : {0, 1, 2}) {
    const double delay = cam == 0 ? 15'000.0 : 35'000.0;  // camera 2 reuses the last delay
    bool varies = false;
    std::int64_t first = 0;
    for (std::int64_t seq = 0; seq < 200; ++seq) {
      const TriggerEvent trigger{seq, 1'000'000'000 + seq * 20'000'000};
      const auto d = exposure_start_ns(c, cam, trigger) - trigger.t_ns;
      EXPECT_NEAR(static_cast<double>(d), delay, 2'000.5);
      if (seq == 0) first = d;
      varies = varies || d != first;
      EXPECT_EQ(exposure_start_ns(c, cam, trigger), exposure_start_ns(c, cam, trigger));
    }
    EXPECT_TRUE(varies);
  }
}

class TempDir {
 public:
  TempDir() : path_(std::filesystem::temp_directory_path() /
                    ("dartcatch_sim_cell_test_" + std::to_string(::getpid()))) {
    std::filesystem::remove_all(path_);
  }
  ~TempDir() { std::filesystem::remove_all(path_); }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

TEST(SimCell, SceneRecordingIsCompleteAndReadable) {
  SceneConfig c;
  c.seed = 12;
  c.throws = 3;
  c.drop_probability = 0.1;
  c.incomplete_probability = 0.1;
  const TempDir dir;
  std::size_t calls = 0, last_done = 0, last_total = 0;
  const auto written = write_scene_recording(dir.path(), c, [&](std::size_t done, std::size_t total) {
    ++calls;
    EXPECT_EQ(done, last_done + 1);
    last_done = done;
    last_total = total;
  });
  ASSERT_TRUE(written) << written.error().message;

  const auto rec = read_recording(dir.path());
  ASSERT_TRUE(rec) << rec.error().message;
  const auto throws = generate_throws(c, DartGeometry{});
  const auto triggers = trigger_schedule(c, throws);
  EXPECT_EQ(rec->exposure_ns, c.exposure_ns);
  ASSERT_EQ(rec->cameras.size(), 2u);
  ASSERT_EQ(rec->triggers.size(), triggers.size());
  EXPECT_EQ(calls, 2 * triggers.size());
  EXPECT_EQ(last_total, 2 * triggers.size());
  for (std::size_t k = 0; k < triggers.size(); ++k) EXPECT_EQ(rec->triggers[k].t_ns, triggers[k].t_ns);

  std::size_t missing = 0, incomplete = 0, frames = 0;
  for (int cam = 0; cam < 2; ++cam) {
    const RecordingCamera& camera = rec->cameras[cam];
    ASSERT_EQ(camera.frames.size(), triggers.size());
    EXPECT_NEAR(camera.calibration.camera_matrix(0, 0), default_rig(c)[cam].camera_matrix(0, 0), 1e-9);
    bool checked_ok = false, checked_incomplete = false;
    for (std::size_t k = 0; k < camera.frames.size(); ++k) {
      const FrameRow& row = camera.frames[k];
      ++frames;
      EXPECT_EQ(row.seq, triggers[k].seq);
      EXPECT_EQ(row.t_ns, exposure_start_ns(c, cam, triggers[k]));
      if (row.status == FrameStatus::missing) {
        ++missing;
        continue;
      }
      if (row.status == FrameStatus::incomplete) ++incomplete;
      if (row.status == FrameStatus::ok && checked_ok) continue;
      if (row.status == FrameStatus::incomplete && checked_incomplete) continue;
      const auto image = load_frame(dir.path(), camera, row);
      ASSERT_TRUE(image) << image.error().message;
      EXPECT_EQ(image->width, c.width);
      EXPECT_EQ(image->height, c.height);
      const auto last_row_max = *std::max_element(image->pixels.end() - image->width, image->pixels.end());
      if (row.status == FrameStatus::incomplete) {
        EXPECT_EQ(last_row_max, 0) << "lost packets leave the frame's end black";
        checked_incomplete = true;
      } else {
        EXPECT_GT(last_row_max, 0);
        checked_ok = true;
      }
    }
  }
  const double missing_rate = static_cast<double>(missing) / static_cast<double>(frames);
  const double incomplete_rate = static_cast<double>(incomplete) / static_cast<double>(frames - missing);
  EXPECT_GT(missing_rate, 0.03);
  EXPECT_LT(missing_rate, 0.2);
  EXPECT_GT(incomplete_rate, 0.03);
  EXPECT_LT(incomplete_rate, 0.2);

  ASSERT_EQ(rec->impacts.size(), throws.size());
  std::size_t expected_truth = 0;
  for (std::size_t i = 0; i < throws.size(); ++i) {
    EXPECT_EQ(rec->impacts[i].throw_id, throws[i].id);
    EXPECT_EQ(rec->impacts[i].t_ns, throws[i].impact_ns);
    EXPECT_NEAR(rec->impacts[i].x, throws[i].impact_xy.x(), 1e-6);
    EXPECT_NEAR(rec->impacts[i].y, throws[i].impact_xy.y(), 1e-6);
    expected_truth += std::count_if(triggers.begin(), triggers.end(), [&](const TriggerEvent& e) {
      return e.t_ns >= throws[i].release_ns && e.t_ns <= throws[i].impact_ns;
    });
  }
  ASSERT_EQ(rec->truth.size(), expected_truth);
  for (const TruthRow& truth : rec->truth) {
    const Throw& t = throws[static_cast<std::size_t>(truth.throw_id)];
    const DartPose pose = dart_pose(t, truth.t_ns);
    EXPECT_NEAR((truth.com - pose.com).norm(), 0.0, 1e-6);
    EXPECT_NEAR((truth.tail - pose.tail(DartGeometry{})).norm(), 0.0, 1e-6);
    EXPECT_GT(truth.tip.z(), -1e-6);
  }
}

}  // namespace
}  // namespace dartcatch::sim
