// The fast detector on the simulator's frames, at every kernel level forced in turn: full
// 656x490 frames (noisy and textured, with distractors, and clean), ROI windows around the
// projected dart (even, odd, clipped at the borders, strips) through detect(view, window), and
// partial-readout renders at their sensor offsets — all identical to the reference, bit for bit.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "dartcatch/drivers/sensor_window.hpp"
#include "dartcatch/drivers/sim/renderer.hpp"
#include "dartcatch/drivers/sim/scene.hpp"
#include "dartcatch/rt/detector/fast_detector.hpp"
#include "dartcatch/rt/detector/reference_detector.hpp"
#include "detector_equivalence.hpp"

namespace dartcatch {
namespace {

struct Cell {
  sim::SceneConfig config;
  sim::DartGeometry geometry;
  std::vector<CameraCalibration> rig;
  std::vector<sim::Throw> throws;
  Cell(std::uint64_t seed, int distractors) {
    config.seed = seed;
    config.throws = 4;
    config.distractors = distractors;
    rig = sim::default_rig(config);
    throws = sim::generate_throws(config, geometry);
  }
};

// Window classes around a point (cx, cy) of the sensor; some reach past the borders when the
// dart is near them, and the last ones are pinned to the borders on purpose.
std::vector<SensorWindow> windows_around(int cx, int cy, int sensor_w, int sensor_h) {
  const int ex = cx & ~1, ey = cy & ~1;  // even, as the partial readout delivers
  return {
      {ex - 64, ey - 64, 128, 128},             // the benchmark's ROI
      {cx - 63, cy - 61, 127, 123},             // odd offsets, odd sizes
      {ex - 20, ey - 20, 41, 40},               // small
      {cx, cy - 40, 1, 80},                     // 1-pixel-wide strip through the dart
      {cx - 40, cy, 80, 1},                     // 1-pixel-high strip
      {cx - 1, cy - 40, 2, 80},                 // 2-pixel strips
      {cx - 40, cy - 1, 80, 2},
      {cx - 200, cy - 150, 400, 300},           // large, usually clipped
      {-11, cy - 64, 128, 128},                 // clipped at the left border
      {sensor_w - 100, cy - 64, 128, 128},      // clipped at the right border
      {cx - 64, -7, 128, 128},                  // clipped at the top
      {cx - 64, sensor_h - 90, 128, 128},       // clipped at the bottom
  };
}

TEST(FastDetectorRendered, FullFramesAndRoisMatchTheReferenceAtEveryLevel) {
  long frames = 0, rois = 0, readouts = 0, with_candidates = 0;
  for (const auto& [seed, distractors, clean] : {std::tuple{11u, 2, false}, std::tuple{5u, 0, false},
                                                 std::tuple{23u, 1, true}}) {
    Cell cell(seed, distractors);
    sim::Renderer renderer(cell.config, cell.geometry, cell.rig);
    renderer.set_clean(clean);
    const int sw = cell.config.width, sh = cell.config.height;
    test::EquivalenceRig rig({}, sw, sh);
    if (frames == 0) test::expect_every_level_forced(rig, "FullFramesAndRoisMatchTheReferenceAtEveryLevel");
    std::int64_t seq = 0;
    for (const sim::Throw& t : cell.throws) {
      for (std::int64_t at = t.release_ns + 5'000'000; at < t.impact_ns; at += 40'000'000) {
        for (int c = 0; c < 2; ++c, ++seq) {
          const BayerImage frame = renderer.render_full(c, seq, at, cell.config.exposure_ns, cell.throws);
          EXPECT_TRUE(rig.check(frame.view(), "rendered full frame", seed * 1000 + static_cast<std::uint64_t>(seq)));
          ++frames;
          with_candidates += rig.reference().stats().filtered_pixels > 0 ? 1 : 0;
          if (rig.gave_up()) return;

          const auto centre = renderer.camera(c).project(
              sim::dart_pose(t, at + cell.config.exposure_ns / 2).tail(cell.geometry));
          if (!centre) continue;
          const int cx = static_cast<int>(std::lround(centre->x())), cy = static_cast<int>(std::lround(centre->y()));
          for (const SensorWindow& w : windows_around(cx, cy, sw, sh)) {
            EXPECT_TRUE(rig.check(frame.view(), w, "rendered ROI", seed * 1000 + static_cast<std::uint64_t>(seq)));
            ++rois;
          }
          // A partial readout of the benchmark's ROI, clipped to the sensor: its own buffer,
          // at its sensor offset.
          const int rx = std::clamp((cx & ~1) - 64, 0, sw - 128), ry = std::clamp((cy & ~1) - 64, 0, sh - 128);
          const BayerImage readout = renderer.render(c, seq, at, cell.config.exposure_ns,
                                                     sim::Window{rx, ry, 128, 128}, cell.throws);
          ASSERT_EQ(readout.offset_x, rx);
          ASSERT_EQ(readout.offset_y, ry);
          EXPECT_TRUE(rig.check(readout.view(), "rendered partial readout", seed * 1000 + static_cast<std::uint64_t>(seq)));
          ++readouts;
        }
      }
    }
  }
  std::printf("%ld full frames (%ld with filtered pixels), %ld ROI windows, %ld partial readouts; levels: %s\n", frames,
              with_candidates, rois, readouts, test::level_list(test::levels_under_test()).c_str());
  EXPECT_GT(frames, 60);
  EXPECT_GT(with_candidates, frames / 2) << "the frames must show the dart";
}

}  // namespace
}  // namespace dartcatch
