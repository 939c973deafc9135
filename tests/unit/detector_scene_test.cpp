// Whole-frame behaviour on synthetic scenes: one dart, no dart, a distractor, edge false colour.
#include <gtest/gtest.h>

#include <cmath>

#include "dartcatch/rt/detector/reference_detector.hpp"
#include "detector_scene.hpp"

namespace dartcatch::rt {
namespace {

using test::Rgb;
using test::RgbImage;

RgbImage textured_background(int w, int h, std::uint64_t seed) {
  RgbImage img(w, h);
  test::paint_grey_texture(img, 8, seed);
  return img;
}

TEST(DetectorScene, BlueDiscOnNoisyTextureGivesOneCandidateAtItsCentre) {
  // The picture covers sensor columns 64.. and rows 32..; the candidate must be in sensor units.
  const int ox = 64, oy = 32;
  for (const auto& [cx, cy] : {std::pair{100.0, 70.0}, std::pair{57.5, 41.0}, std::pair{140.3, 90.8}}) {
    RgbImage img = textured_background(200, 140, 7);
    img.fill_disc(cx, cy, 12.0, test::kDartBlue);
    test::add_noise(img, 12, 11);
    const BayerImage bayer = test::mosaic(img, ox, oy);

    ReferenceDetector detector({}, 200, 140);
    const auto found = detector.detect(bayer.view());
    // The noise really makes stray dart-coloured pixels; the 3x3 filter has work to do.
    EXPECT_GT(detector.stats().dart_pixels, detector.stats().filtered_pixels);
    ASSERT_EQ(found.size(), 1u) << "disc at " << cx << "," << cy;
    EXPECT_NEAR(found[0].x, cx + ox, 0.5);
    EXPECT_NEAR(found[0].y, cy + oy, 0.5);
    EXPECT_EQ(found[0].score, 25);
    // About the disc's area minus the ring the filter peels off.
    EXPECT_GT(found[0].pixels, 300);
    EXPECT_LT(found[0].pixels, 460);
    EXPECT_GE(found[0].cov_xx, 0.01);  // at least base_sigma_px²
    EXPECT_LT(found[0].cov_xx, 1.0);
    EXPECT_GE(found[0].cov_yy, 0.01);
    EXPECT_LT(found[0].cov_yy, 1.0);
    EXPECT_FALSE(detector.stats().truncated);
  }
}

TEST(DetectorScene, DartFreeNoisyFrameGivesNothing) {
  RgbImage img = textured_background(240, 160, 3);
  img.fill_rect(10, 10, 60, 50, Rgb{40, 160, 170});    // cyan-ish, 185 deg
  img.fill_rect(70, 10, 120, 50, Rgb{60, 40, 170});    // purple-ish, 249 deg
  img.fill_rect(130, 10, 180, 50, Rgb{5, 15, 30});     // navy: blue hue, value too low
  img.fill_rect(190, 10, 235, 50, Rgb{150, 200, 250}); // sky: blue hue, value too high
  img.fill_rect(10, 90, 60, 150, Rgb{200, 60, 40});    // red
  img.fill_rect(70, 90, 120, 150, Rgb{60, 170, 60});   // green
  img.fill_rect(130, 90, 180, 150, Rgb{210, 200, 60}); // yellow
  img.fill_disc(210, 120, 20, Rgb{120, 120, 125});     // bluish grey: chroma too low
  test::add_noise(img, 12, 5);
  const BayerImage bayer = test::mosaic(img);

  ReferenceDetector detector({}, 240, 160);
  const auto found = detector.detect(bayer.view());
  EXPECT_GT(detector.stats().dart_pixels, 0);  // the frame is not trivially empty
  EXPECT_EQ(found.size(), 0u);
  EXPECT_FALSE(detector.stats().truncated);
}

TEST(DetectorScene, BiggerBlobComesBeforeTheDistractor) {
  RgbImage img = textured_background(220, 120, 9);
  img.fill_disc(160, 60, 7.0, test::kDartBlue);   // distractor, drawn first in scan order
  img.fill_disc(50, 70, 12.0, test::kDartBlue);
  test::add_noise(img, 6, 13);
  const BayerImage bayer = test::mosaic(img);

  ReferenceDetector detector({}, 220, 120);
  const auto found = detector.detect(bayer.view());
  ASSERT_EQ(found.size(), 2u);
  EXPECT_EQ(found[0].score, 25);
  EXPECT_EQ(found[1].score, 25);  // both hold a full 5x5 box: region size decides
  EXPECT_GT(found[0].pixels, found[1].pixels);
  EXPECT_NEAR(found[0].x, 50, 0.5);
  EXPECT_NEAR(found[0].y, 70, 0.5);
  EXPECT_NEAR(found[1].x, 160, 0.5);
  EXPECT_NEAR(found[1].y, 60, 0.5);
}

TEST(DetectorScene, MaxCandidatesKeepsTheBestAndFlagsTruncation) {
  RgbImage img(300, 60, Rgb{100, 100, 100});
  for (int k = 0; k < 5; ++k) img.fill_disc(30 + 60 * k, 30, 5.0 + k, test::kDartBlue);
  const BayerImage bayer = test::mosaic(img);
  DetectorConfig config;
  config.max_candidates = 3;
  ReferenceDetector detector(config, 300, 60);
  const auto found = detector.detect(bayer.view());
  ASSERT_EQ(found.size(), 3u);
  EXPECT_TRUE(detector.stats().truncated);
  // Biggest discs first: they sit furthest right.
  EXPECT_NEAR(found[0].x, 270, 0.5);
  EXPECT_NEAR(found[1].x, 210, 0.5);
  EXPECT_NEAR(found[2].x, 150, 0.5);
}

TEST(DetectorScene, EdgeFalseColourDoesNotSurviveTheFilter) {
  // Sharp edges between light grey or yellow and dark make 1-pixel lines of blue false colour
  // in 2x2 windows that take B from the light side and R from the dark side.
  const Rgb light{150, 150, 150}, pale_yellow{170, 160, 140}, dark{20, 20, 20};
  RgbImage img(160, 120, dark);
  img.fill_rect(20, 10, 60, 110, light);          // vertical and horizontal edges, both phases
  img.fill_rect(80, 11, 121, 61, pale_yellow);    // odd sides: the other phases
  for (int y = 70; y < 115; ++y)                  // staircase diagonal edge
    for (int x = 70; x < 70 + (y - 70); ++x) img.at(x, y) = light;
  img.fill_rect(130, 10, 131, 110, light);        // 1-pixel line
  img.fill_rect(140, 10, 142, 110, light);        // 2-pixel line
  img.fill_rect(150, 10, 151, 110, pale_yellow);  // 1-pixel line
  test::add_noise(img, 3, 21);
  const BayerImage bayer = test::mosaic(img);

  ReferenceDetector detector({}, 160, 120);
  const auto found = detector.detect(bayer.view());
  EXPECT_GT(detector.stats().dart_pixels, 200);  // the false colour is there...
  EXPECT_EQ(detector.stats().filtered_pixels, 0);  // ...and the 3x3 filter removes it all
  EXPECT_EQ(found.size(), 0u);
}

TEST(DetectorScene, NearbyBlobsStaySeparate) {
  // A 12 px gap is less than a leaf: grouping must look at the pixels, not the raw leaves, or
  // the two tie sets merge and the centroid lands in the gap.
  RgbImage img = textured_background(160, 100, 23);
  img.fill_disc(60, 50, 7.0, test::kDartBlue);
  img.fill_disc(86, 53, 7.0, test::kDartBlue);
  test::add_noise(img, 6, 29);
  ReferenceDetector detector({}, 160, 100);
  const auto found = detector.detect(test::mosaic(img).view());
  ASSERT_EQ(found.size(), 2u);
  const bool left_first = found[0].x < found[1].x;
  const Candidate& left = found[left_first ? 0 : 1];
  const Candidate& right = found[left_first ? 1 : 0];
  EXPECT_NEAR(left.x, 60, 0.5);
  EXPECT_NEAR(left.y, 50, 0.5);
  EXPECT_NEAR(right.x, 86, 0.5);
  EXPECT_NEAR(right.y, 53, 0.5);
}

TEST(DetectorScene, SplitTerminatesForEveryLeafSize) {
  // Plane sides of leaf_size + 1 (even leaf_size) once made a child equal to its parent.
  RgbImage img(18, 18, test::kWhite);
  img.fill_rect(5, 6, 14, 15, test::kDartBlue);  // filtered 6x6 at [6,11] x [7,12]
  const BayerImage bayer = test::mosaic(img);
  for (int leaf : {-3, 0, 1, 2, 3, 4, 5, 6, 7, 8, 15, 16, 17, 32}) {
    DetectorConfig config;
    config.leaf_size = leaf;
    ReferenceDetector detector(config, 18, 18);
    const auto found = detector.detect(bayer.view());
    EXPECT_FALSE(detector.stats().truncated);
    // Leaves of 2x2 can never hold min_pixels = 6, and 3x3 ones (no overlap: leaf_size/4 = 0)
    // rarely fall wholly inside the blob; terminating is all that is asked of them.
    if (leaf < 4) continue;
    ASSERT_EQ(found.size(), 1u) << "leaf_size " << leaf;
    EXPECT_EQ(found[0].x, 9.0) << "leaf_size " << leaf;
    EXPECT_EQ(found[0].y, 10.0) << "leaf_size " << leaf;
  }
}

}  // namespace
}  // namespace dartcatch::rt
