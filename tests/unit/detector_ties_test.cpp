// Hand-made filtered patterns whose best 5x5 boxes and ties are known exactly. Dart blue on
// white, no noise: a 2x2 window with any white pixel has a channel at 510 (value too high) or
// a green-dominated hue, so the dart mask is exactly the windows wholly inside the blue.
#include <gtest/gtest.h>

#include "dartcatch/rt/detector/reference_detector.hpp"
#include "detector_scene.hpp"

namespace dartcatch::rt {
namespace {

constexpr int kOffsetX = 10, kOffsetY = 20;  // the window's place on the sensor

BayerImage scene(const test::RgbImage& img) { return test::mosaic(img, kOffsetX, kOffsetY); }

// These tests are about the paper's rule; the default position is the blob centroid.
DetectorConfig paper_rule() {
  DetectorConfig config{};
  config.position = CandidatePosition::tie_centroid;
  config.base_sigma_px = 0.5;  // the expected covariances below add 0.25
  return config;
}

TEST(DetectorTies, RectangleTiesGiveTheirCentroidAndSpread) {
  // Blue mosaic columns [a, a+10), rows [b, b+9): mask windows [a, a+8] x [b, b+7], which the
  // 7-of-9 filter peels to 7 x 6 pixels [a+1, a+7] x [b+1, b+6]. Full 5x5 boxes are centred on
  // i in {a+3, a+4, a+5}, j in {b+3, b+4}: six ties.
  const int a = 21, b = 30;
  test::RgbImage img(64, 64, test::kWhite);
  img.fill_rect(a, b, a + 10, b + 9, test::kDartBlue);
  ReferenceDetector detector(paper_rule(), 64, 64);
  const auto found = detector.detect(scene(img).view());
  EXPECT_EQ(detector.stats().dart_pixels, 9 * 8);
  EXPECT_EQ(detector.stats().filtered_pixels, 7 * 6);
  ASSERT_EQ(found.size(), 1u);
  EXPECT_EQ(found[0].score, 25);
  EXPECT_EQ(found[0].pixels, 42);
  EXPECT_EQ(found[0].x, a + 4 + 0.5 + kOffsetX);  // the mosaic rectangle's centre, a + 4.5
  EXPECT_EQ(found[0].y, b + 3.5 + 0.5 + kOffsetY);
  // Centroid variance = spread / n with n = 6 ties, plus base_sigma_px² = 0.25.
  EXPECT_DOUBLE_EQ(found[0].cov_xx, 24.0 / 36.0 / 6.0 + 0.25);  // var{-1,0,1} = 2/3
  EXPECT_DOUBLE_EQ(found[0].cov_xy, 0.0);
  EXPECT_DOUBLE_EQ(found[0].cov_yy, 0.25 / 6.0 + 0.25);  // var{0,1} = 1/4
}

TEST(DetectorTies, DiagonalTiesGiveCorrelatedSpread) {
  // With min_neighbours = 1 the filter keeps every dart pixel. Blue mosaic squares
  // [p, p+6)^2 and [p+1, p+7)^2 give the mask [p, p+4]^2 u [p+1, p+5]^2 (34 pixels): only the
  // boxes centred on (p+2, p+2) and (p+3, p+3) are full.
  const int p = 25;
  test::RgbImage img(64, 64, test::kWhite);
  img.fill_rect(p, p, p + 6, p + 6, test::kDartBlue);
  img.fill_rect(p + 1, p + 1, p + 7, p + 7, test::kDartBlue);
  DetectorConfig config = paper_rule();
  config.min_neighbours = 1;
  ReferenceDetector detector(config, 64, 64);
  const auto found = detector.detect(scene(img).view());
  EXPECT_EQ(detector.stats().filtered_pixels, 34);
  ASSERT_EQ(found.size(), 1u);
  EXPECT_EQ(found[0].score, 25);
  EXPECT_EQ(found[0].pixels, 34);
  EXPECT_EQ(found[0].x, p + 2.5 + 0.5 + kOffsetX);
  EXPECT_EQ(found[0].y, p + 2.5 + 0.5 + kOffsetY);
  // Two ties: spread 0.25 in x, y and xy, divided by n = 2, plus 0.25.
  EXPECT_DOUBLE_EQ(found[0].cov_xx, 0.125 + 0.25);
  EXPECT_DOUBLE_EQ(found[0].cov_xy, 0.125);
  EXPECT_DOUBLE_EQ(found[0].cov_yy, 0.125 + 0.25);
}

TEST(DetectorTies, SmallBlobTiesWhereverTheBoxCoversIt) {
  // A 3x3 filtered blob (blue mosaic 4x4, min_neighbours 1): every box centred within one
  // pixel of its centre holds all 9, so nine ties with their centroid on the blob centre.
  const int q = 40, r = 17;
  test::RgbImage img(64, 64, test::kWhite);
  img.fill_rect(q, r, q + 4, r + 4, test::kDartBlue);
  DetectorConfig config = paper_rule();
  config.min_neighbours = 1;
  config.base_sigma_px = 0.0;
  ReferenceDetector detector(config, 64, 64);
  const auto found = detector.detect(scene(img).view());
  ASSERT_EQ(found.size(), 1u);
  EXPECT_EQ(found[0].score, 9);
  EXPECT_EQ(found[0].pixels, 9);
  EXPECT_EQ(found[0].x, q + 1 + 0.5 + kOffsetX);
  EXPECT_EQ(found[0].y, r + 1 + 0.5 + kOffsetY);
  EXPECT_DOUBLE_EQ(found[0].cov_xx, 2.0 / 3.0 / 9.0);
  EXPECT_DOUBLE_EQ(found[0].cov_xy, 0.0);
  EXPECT_DOUBLE_EQ(found[0].cov_yy, 2.0 / 3.0 / 9.0);
}

TEST(DetectorTies, TooFewPixelsMakeNoCandidate) {
  // A 2x2 filtered blob holds 4 < min_pixels = 6 filtered pixels.
  test::RgbImage img(64, 64, test::kWhite);
  img.fill_rect(30, 30, 33, 33, test::kDartBlue);
  DetectorConfig config = paper_rule();
  config.min_neighbours = 1;
  ReferenceDetector detector(config, 64, 64);
  EXPECT_TRUE(detector.detect(scene(img).view()).empty());
  EXPECT_EQ(detector.stats().filtered_pixels, 4);
  EXPECT_EQ(detector.stats().regions, 0);
  config.min_pixels = 4;
  ReferenceDetector lenient(config, 64, 64);
  EXPECT_EQ(lenient.detect(scene(img).view()).size(), 1u);
}

TEST(DetectorTies, BlobCentroidIsTheMeanOfTheFilteredPixels) {
  // An L: a 10x9 blue block plus a 10x4 arm to its right. The filtered pixels are the block's
  // 7x6 interior [a+1, a+7] x [b+1, b+6] plus the arm's [a+8, a+18] x [b+1, b+2]... counted
  // from the detector's own filtered mask, so the test checks the arithmetic, not the filter.
  const int a = 21, b = 30;
  test::RgbImage img(64, 64, test::kWhite);
  img.fill_rect(a, b, a + 10, b + 9, test::kDartBlue);
  img.fill_rect(a + 10, b, a + 20, b + 4, test::kDartBlue);
  DetectorConfig config;
  ASSERT_EQ(config.position, CandidatePosition::blob_centroid);
  ReferenceDetector detector(config, 64, 64);
  const auto found = detector.detect(scene(img).view());
  ASSERT_EQ(found.size(), 1u);
  const auto mask = detector.filtered_mask();
  double n = 0, si = 0, sj = 0;
  for (int j = 0; j < detector.plane_height(); ++j) {
    for (int i = 0; i < detector.plane_width(); ++i) {
      if (mask[static_cast<std::size_t>(j * detector.plane_width() + i)] == 0) continue;
      ++n;
      si += i;
      sj += j;
    }
  }
  ASSERT_GT(n, 42);  // the arm survived the filter
  EXPECT_EQ(found[0].x, si / n + 0.5 + kOffsetX);
  EXPECT_EQ(found[0].y, sj / n + 0.5 + kOffsetY);
  // The paper's rule puts it at the block's full 5x5 boxes instead: further left.
  ReferenceDetector paper(paper_rule(), 64, 64);
  const auto tie = paper.detect(scene(img).view());
  ASSERT_EQ(tie.size(), 1u);
  EXPECT_LT(tie[0].x, found[0].x - 1.0);
}

}  // namespace
}  // namespace dartcatch::rt
