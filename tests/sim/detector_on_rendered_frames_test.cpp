// The reference detector on the simulator's frames: it finds the rendered flight where the
// camera model projects the flight's centre, and nothing when no dart is in view.
#include <gtest/gtest.h>

#include <cmath>

#include "dartcatch/drivers/sim/renderer.hpp"
#include "dartcatch/drivers/sim/scene.hpp"
#include "dartcatch/rt/detector/reference_detector.hpp"

namespace dartcatch {
namespace {

struct Cell {
  sim::SceneConfig config;
  sim::DartGeometry geometry;
  std::vector<CameraCalibration> rig;
  std::vector<sim::Throw> throws;
  explicit Cell(std::uint64_t seed, double wobble_deg = 0.0) {
    config.seed = seed;
    config.throws = 8;
    config.wobble_max_deg = wobble_deg;
    rig = sim::default_rig(config);
    throws = sim::generate_throws(config, geometry);
  }
};

// The flight's projected centre is where the camera model puts the 3D flight centre at
// mid-exposure. The rendered flight is not always centred on it: seen nearly head-on (the
// cameras stand beside the board) the barrel and shaft hide part of it, and far away its vanes
// are 1-2 px lines that the 7-of-9 filter removes by design. So the test demands what the
// physics allows, over every clean frame with the flight well inside the image: found in
// >= 95 %, within 1 px in >= 95 % of those, rms < 0.5 px and never beyond 2 px.
TEST(DetectorOnRenderedFrames, FindsTheFlightWithinOnePixelOfItsProjectedCentreOnCleanFrames) {
  Cell cell(11);
  sim::Renderer renderer(cell.config, cell.geometry, cell.rig);
  renderer.set_clean(true);
  rt::ReferenceDetector detector({}, cell.config.width, cell.config.height);
  int frames = 0, found_count = 0, within_1px = 0;
  double worst = 0.0, sum_squares = 0.0;
  for (const sim::Throw& t : cell.throws) {
    for (std::int64_t at = t.release_ns + 10'000'000; at < t.impact_ns; at += 20'000'000) {
      for (int c = 0; c < 2; ++c) {
        const std::int64_t mid = at + cell.config.exposure_ns / 2;
        const auto centre = renderer.camera(c).project(sim::dart_pose(t, mid).tail(cell.geometry));
        // Only where the whole flight is well inside the image (a cut blob is flagged clipped).
        if (!centre || !renderer.camera(c).in_image(*centre, 40.0)) continue;
        ++frames;
        const BayerImage frame = renderer.render_full(c, 0, at, cell.config.exposure_ns, cell.throws);
        const auto found = detector.detect(frame.view());
        ASSERT_LE(found.size(), 1u) << "one dart, nothing else on a clean frame";
        if (found.empty()) continue;
        ++found_count;
        const double error = std::hypot(found[0].x - centre->x(), found[0].y - centre->y());
        EXPECT_LT(error, 2.0) << "throw " << t.id << " camera " << c << " t " << at;
        EXPECT_FALSE(found[0].clipped);
        within_1px += error < 1.0 ? 1 : 0;
        worst = std::max(worst, error);
        sum_squares += error * error;
      }
    }
  }
  ASSERT_GT(frames, 100);
  const double rms = std::sqrt(sum_squares / std::max(found_count, 1));
  std::printf("%d clean frames: flight found in %d, within 1 px in %d, rms %.2f px, worst %.2f px\n", frames,
              found_count, within_1px, rms, worst);
  EXPECT_GE(found_count, 0.95 * frames);
  EXPECT_GE(within_1px, 0.95 * found_count);
  EXPECT_LT(rms, 0.5);
}

TEST(DetectorOnRenderedFrames, FindsNothingWithoutADartOnTexturedNoisyFrames) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    Cell cell(seed);
    sim::Renderer renderer(cell.config, cell.geometry, cell.rig);
    rt::ReferenceDetector detector({}, cell.config.width, cell.config.height);
    for (int c = 0; c < 2; ++c) {
      for (std::int64_t seq = 0; seq < 3; ++seq) {
        // Before the first release: background, clutter and noise only.
        const BayerImage frame = renderer.render_full(c, seq, cell.throws[0].release_ns - 50'000'000 + seq,
                                                      cell.config.exposure_ns, cell.throws);
        EXPECT_TRUE(detector.detect(frame.view()).empty()) << "seed " << seed << " camera " << c;
        EXPECT_GT(detector.stats().dart_pixels, 0) << "the false-colour fringes the 3x3 filter removes";
      }
    }
  }
}

TEST(DetectorOnRenderedFrames, FindsTheDartAndTheDistractorsOnNoisyFrames) {
  Cell cell(5);
  cell.config.distractors = 2;
  sim::Renderer renderer(cell.config, cell.geometry, cell.rig);
  rt::ReferenceDetector detector({}, cell.config.width, cell.config.height);
  const sim::Throw& t = cell.throws[0];
  const std::int64_t at = t.release_ns + 100'000'000;
  const auto centre = renderer.camera(0).project(sim::dart_pose(t, at + cell.config.exposure_ns / 2).tail(cell.geometry));
  ASSERT_TRUE(centre && renderer.camera(0).in_image(*centre, 40.0));
  const BayerImage frame = renderer.render_full(0, 7, at, cell.config.exposure_ns, cell.throws);
  const auto found = detector.detect(frame.view());
  ASSERT_GE(found.size(), 2u) << "the dart and at least one distractor";
  double nearest = 1e9;
  for (const rt::Candidate& c : found) nearest = std::min(nearest, std::hypot(c.x - centre->x(), c.y - centre->y()));
  EXPECT_LT(nearest, 1.5) << "a distractor must not hide the dart";
}

}  // namespace
}  // namespace dartcatch
