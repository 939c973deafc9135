// Region-of-interest windows: the same sensor content gives the same answer in sensor
// coordinates, whatever window it is read through; degenerate windows are harmless.
#include <gtest/gtest.h>

#include <vector>

#include "dartcatch/rt/detector/reference_detector.hpp"
#include "detector_scene.hpp"

namespace dartcatch::rt {
namespace {

constexpr int kSensorW = 320, kSensorH = 240;

// Three discs, one in the middle and two against the sensor corners' borders.
BayerImage sensor_frame() {
  test::RgbImage img(kSensorW, kSensorH);
  test::paint_grey_texture(img, 8, 17);
  img.fill_disc(150.3, 110.6, 12.0, test::kDartBlue);
  img.fill_disc(14.0, 13.5, 9.0, test::kDartBlue);
  img.fill_disc(305.5, 226.0, 9.0, test::kDartBlue);
  test::add_noise(img, 10, 19);
  return test::mosaic(img);
}

const Candidate* nearest(std::span<const Candidate> found, double x, double y) {
  const Candidate* best = nullptr;
  double best_d = 1e9;
  for (const Candidate& c : found) {
    const double d = (c.x - x) * (c.x - x) + (c.y - y) * (c.y - y);
    if (d < best_d) best_d = d, best = &c;
  }
  return best_d < 4.0 ? best : nullptr;
}

struct Window {
  int x, y, w, h;
};

TEST(DetectorRoi, WindowsFindTheFullFrameCandidatesInSensorCoordinates) {
  const BayerImage sensor = sensor_frame();
  ReferenceDetector full_detector({}, kSensorW, kSensorH);
  const std::vector<Candidate> full(full_detector.detect(sensor.view()).begin(),
                                    full_detector.detect(sensor.view()).end());
  ASSERT_EQ(full.size(), 3u);

  ReferenceDetector roi_detector({}, kSensorW, kSensorH);
  const Window windows[] = {
      {120, 80, 64, 64},   // even everything
      {118, 82, 63, 61},   // odd width and height
      {121, 81, 60, 57},   // odd offsets: the phase still comes from the sensor
      {0, 0, 41, 39},      // against the top-left border
      {272, 196, 48, 44},  // against the bottom-right border
      {0, 0, kSensorW, kSensorH},
  };
  for (const Window& w : windows) {
    const auto found = roi_detector.detect(test::window(sensor, w.x, w.y, w.w, w.h));
    ASSERT_FALSE(found.empty()) << w.x << "," << w.y;
    for (const Candidate& c : found) {
      // Every window candidate is one of the full frame's, to rounding of the offset sum.
      const Candidate* ref = nearest(full, c.x, c.y);
      ASSERT_NE(ref, nullptr) << "window " << w.x << "," << w.y << " found " << c.x << "," << c.y;
      EXPECT_NEAR(c.x, ref->x, 1e-9);
      EXPECT_NEAR(c.y, ref->y, 1e-9);
      EXPECT_EQ(c.score, ref->score);
      EXPECT_DOUBLE_EQ(c.cov_xx, ref->cov_xx);
      EXPECT_DOUBLE_EQ(c.cov_xy, ref->cov_xy);
      EXPECT_DOUBLE_EQ(c.cov_yy, ref->cov_yy);
    }
  }
}

TEST(DetectorRoi, WindowColourPlaneIsTheFullPlanesSubBlock) {
  const BayerImage sensor = sensor_frame();
  ReferenceDetector full_detector({}, kSensorW, kSensorH);
  full_detector.detect(sensor.view());
  const auto full_mask = full_detector.dart_mask();
  ReferenceDetector roi_detector({}, kSensorW, kSensorH);
  for (const Window& w : {Window{131, 93, 40, 35}, Window{130, 92, 41, 36}, Window{0, 1, 9, 5}}) {
    roi_detector.detect(test::window(sensor, w.x, w.y, w.w, w.h));
    ASSERT_EQ(roi_detector.plane_width(), w.w - 1);
    ASSERT_EQ(roi_detector.plane_height(), w.h - 1);
    const auto mask = roi_detector.dart_mask();
    int differences = 0;
    for (int j = 0; j < w.h - 1; ++j)
      for (int i = 0; i < w.w - 1; ++i)
        differences += mask[static_cast<std::size_t>(j) * (w.w - 1) + i] !=
                       full_mask[static_cast<std::size_t>(j + w.y) * (kSensorW - 1) + i + w.x];
    EXPECT_EQ(differences, 0) << w.x << "," << w.y;
  }
}

TEST(DetectorRoi, DegenerateWindowsGiveNothing) {
  const BayerImage sensor = sensor_frame();
  ReferenceDetector detector({}, 64, 48);
  // 1-pixel strips, 1x1, 0x0 and a 2x1 strip: no colour plane at all.
  for (const Window& w : {Window{140, 100, 1, 40}, Window{130, 110, 40, 1}, Window{150, 110, 1, 1},
                          Window{150, 110, 0, 0}, Window{150, 110, 2, 1}}) {
    const auto found = detector.detect(test::window(sensor, w.x, w.y, w.w, w.h));
    EXPECT_TRUE(found.empty());
    EXPECT_FALSE(detector.stats().truncated);
    EXPECT_EQ(detector.plane_width(), 0);
    EXPECT_TRUE(detector.dart_mask().empty());
  }
  // 2x2 inside the disc: one dart pixel, too few to be a candidate.
  EXPECT_TRUE(detector.detect(test::window(sensor, 150, 110, 2, 2)).empty());
  EXPECT_EQ(detector.stats().dart_pixels, 1);
  // Larger than the construction size in either direction: refused and flagged.
  for (const Window& w : {Window{120, 80, 65, 48}, Window{120, 80, 64, 49}}) {
    EXPECT_TRUE(detector.detect(test::window(sensor, w.x, w.y, w.w, w.h)).empty());
    EXPECT_TRUE(detector.stats().truncated);
  }
  // The detector is still fine afterwards.
  const auto found = detector.detect(test::window(sensor, 120, 80, 64, 48));
  ASSERT_EQ(found.size(), 1u);
  EXPECT_FALSE(detector.stats().truncated);
  EXPECT_NEAR(found[0].x, 150.3, 0.5);
  EXPECT_NEAR(found[0].y, 110.6, 0.5);
}

}  // namespace
}  // namespace dartcatch::rt
