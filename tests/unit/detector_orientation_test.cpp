// The candidate's principal axis (Candidate::axis_*, docs/detector.md "Orientation"): elongated
// blobs rendered at known angles, sizes, sub-pixel centres and sensor offsets give their angle
// back within 2 degrees, with every kernel level bit for bit the reference's.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>
#include <numbers>

#include "dartcatch/rt/detector/fast_detector.hpp"
#include "dartcatch/rt/detector/reference_detector.hpp"
#include "detector_equivalence.hpp"
#include "detector_scene.hpp"

namespace dartcatch::rt {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// Pixels whose centre lies inside the ellipse with semi-axes (major, minor), the major one at
// `angle` from +x toward +y (image coordinates, y down).
void fill_ellipse(test::RgbImage& image, double cx, double cy, double major, double minor, double angle,
                  test::Rgb colour) {
  const double c = std::cos(angle), s = std::sin(angle);
  for (int y = 0; y < image.height(); ++y)
    for (int x = 0; x < image.width(); ++x) {
      const double dx = x - cx, dy = y - cy;
      const double u = c * dx + s * dy, v = -s * dx + c * dy;
      if ((u * u) / (major * major) + (v * v) / (minor * minor) <= 1.0) image.at(x, y) = colour;
    }
}

// Difference of two axis angles (an axis has no sign: modulo pi), in [0, pi/2].
double axis_difference(double a, double b) {
  double d = std::fmod(std::abs(a - b), std::numbers::pi);
  return std::min(d, std::numbers::pi - d);
}

struct Shape {
  double major, minor;
};

void print_errors(const char* what, std::vector<double> errors_deg) {
  std::sort(errors_deg.begin(), errors_deg.end());
  std::printf("[orientation] %s: %zu blobs, axis error median %.3f, worst %.3f deg\n", what, errors_deg.size(),
              errors_deg[errors_deg.size() / 2], errors_deg.back());
}

TEST(DetectorOrientation, ElongatedBlobsGiveTheirAngleWithinTwoDegrees) {
  const Shape shapes[] = {{26.0, 7.0}, {20.0, 8.0}, {20.0, 5.0}};
  const std::pair<double, double> centres[] = {{60.0, 50.0}, {63.4, 47.7}, {58.5, 52.25}};
  const std::pair<int, int> offsets[] = {{0, 0}, {37, 12}, {120, 81}};
  double worst_deg = 0.0;
  int cases = 0;
  for (const Shape& shape : shapes) {
    for (int k = 0; k < 24; ++k) {
      const double angle = (-90.0 + 7.5 * k + 1.3) * kDeg;  // every 7.5 deg, off the pixel grid's axes
      const auto [cx, cy] = centres[k % 3];
      const auto [ox, oy] = offsets[(k / 3) % 3];
      test::RgbImage img(120, 100, test::Rgb{110, 110, 110});
      test::paint_grey_texture(img, 8, 5 + static_cast<std::uint64_t>(k));
      fill_ellipse(img, cx, cy, shape.major, shape.minor, angle, test::kDartBlue);
      test::add_noise(img, 10, 100 + static_cast<std::uint64_t>(k));
      const BayerImage bayer = test::mosaic(img, ox, oy);
      ReferenceDetector detector({}, 120, 100);
      const auto found = detector.detect(bayer.view());
      ASSERT_EQ(found.size(), 1u) << "shape " << shape.major << "x" << shape.minor << " angle " << angle / kDeg;
      const Candidate& c = found[0];
      const double error = axis_difference(c.axis_angle, angle);
      worst_deg = std::max(worst_deg, error / kDeg);
      EXPECT_LT(error, 2.0 * kDeg) << "shape " << shape.major << "x" << shape.minor << " angle " << angle / kDeg
                                   << " found " << c.axis_angle / kDeg;
      EXPECT_GT(c.axis_angle, -std::numbers::pi / 2.0);
      EXPECT_LE(c.axis_angle, std::numbers::pi / 2.0);
      // A uniform ellipse's spread along its semi-axis s is s²/4; the filter peels ~1 px of rim.
      const double peeled = (shape.major - 1.0) * (shape.major - 1.0) / 4.0;
      EXPECT_NEAR(c.axis_major_px2, peeled, 0.2 * peeled);
      EXPECT_LT(c.axis_minor_px2, c.axis_major_px2);
      EXPECT_GT(c.axis_sigma, 0.0);
      EXPECT_LT(c.axis_sigma, 2.0 * kDeg);
      ++cases;
    }
  }
  std::printf("[orientation] %d blobs, worst axis error %.3f deg\n", cases, worst_deg);
}

// Small blobs (the simulator's far flights are 10-20 px): not within 2 degrees, but within what
// the candidate states (3 sigma), and the stated sigma is not wildly pessimistic either.
TEST(DetectorOrientation, SmallBlobsStayWithinTheirStatedSigma) {
  for (const Shape shape : {Shape{11.0, 5.0}, Shape{8.0, 4.0}}) {
    std::vector<double> errors, whitened;
    for (int k = 0; k < 48; ++k) {
      const double angle = (-90.0 + 3.75 * k + 0.7) * kDeg;
      test::RgbImage img(80, 80, test::Rgb{110, 110, 110});
      test::paint_grey_texture(img, 8, 200 + static_cast<std::uint64_t>(k));
      fill_ellipse(img, 40.0 + 0.25 * (k % 4), 40.0 + 0.25 * (k % 3), shape.major, shape.minor, angle, test::kDartBlue);
      test::add_noise(img, 10, 300 + static_cast<std::uint64_t>(k));
      const BayerImage bayer = test::mosaic(img, k % 2, (k / 2) % 2);
      ReferenceDetector detector({}, 80, 80);
      const auto found = detector.detect(bayer.view());
      ASSERT_EQ(found.size(), 1u);
      const double error = axis_difference(found[0].axis_angle, angle);
      errors.push_back(error / kDeg);
      whitened.push_back(error / found[0].axis_sigma);
      EXPECT_LT(error, 3.0 * found[0].axis_sigma) << shape.major << "x" << shape.minor << " angle " << angle / kDeg;
    }
    double mean_square = 0.0;
    for (double w : whitened) mean_square += w * w / static_cast<double>(whitened.size());
    char what[64];
    std::snprintf(what, sizeof what, "%gx%g (mean squared error/sigma %.2f)", shape.major, shape.minor, mean_square);
    print_errors(what, errors);
    EXPECT_GT(mean_square, 0.05);
  }
}

TEST(DetectorOrientation, StatedSigmaGrowsAsTheBlobRoundsAndIsLargeForADisc) {
  double previous = 0.0;
  for (const double minor : {5.0, 8.0, 11.0, 13.0}) {
    test::RgbImage img(100, 100, test::Rgb{110, 110, 110});
    fill_ellipse(img, 50.0, 50.0, 14.0, minor, 30.0 * kDeg, test::kDartBlue);
    const BayerImage bayer = test::mosaic(img);
    ReferenceDetector detector({}, 100, 100);
    const auto found = detector.detect(bayer.view());
    ASSERT_EQ(found.size(), 1u);
    EXPECT_GT(found[0].axis_sigma, previous) << "minor " << minor;
    previous = found[0].axis_sigma;
  }
  test::RgbImage img(100, 100, test::Rgb{110, 110, 110});
  img.fill_disc(50.0, 50.0, 12.0, test::kDartBlue);  // symmetric under x <-> y and mirrors
  const BayerImage bayer = test::mosaic(img);
  ReferenceDetector detector({}, 100, 100);
  const auto found = detector.detect(bayer.view());
  ASSERT_EQ(found.size(), 1u);
  EXPECT_GT(found[0].axis_sigma, 10.0 * kDeg);
  EXPECT_NEAR(found[0].axis_major_px2, found[0].axis_minor_px2, 0.05 * found[0].axis_major_px2);
}

TEST(DetectorOrientation, EveryKernelLevelGivesTheReferenceBitsOnRotatedBlobs) {
  DetectorConfig tie_config;
  tie_config.position = CandidatePosition::tie_centroid;  // orientation is the blob's in both modes
  for (const DetectorConfig& config : {DetectorConfig{}, tie_config}) {
    test::EquivalenceRig rig(config, 160, 120);
    for (int k = 0; k < 12; ++k) {
      test::RgbImage img(160, 120, test::Rgb{110, 110, 110});
      test::paint_grey_texture(img, 8, 40 + static_cast<std::uint64_t>(k));
      fill_ellipse(img, 50.0 + k, 40.0, 18.0, 5.0 + 0.5 * k, (15.0 * k - 80.0) * kDeg, test::kDartBlue);
      fill_ellipse(img, 120.0, 80.0 - k, 9.0, 6.0, (-11.0 * k) * kDeg, test::kDartBlue);
      test::add_noise(img, 14, 70 + static_cast<std::uint64_t>(k));
      const BayerImage bayer = test::mosaic(img, k, 2 * k + 1);
      EXPECT_TRUE(rig.check(bayer.view(), "rotated ellipses", static_cast<std::uint64_t>(k)));
    }
  }
}

TEST(DetectorOrientation, TieModeReportsTheBlobsOrientationToo) {
  test::RgbImage img(100, 100, test::Rgb{110, 110, 110});
  fill_ellipse(img, 50.0, 50.0, 20.0, 6.0, 50.0 * kDeg, test::kDartBlue);
  const BayerImage bayer = test::mosaic(img);
  DetectorConfig blob_config, tie_config;
  tie_config.position = CandidatePosition::tie_centroid;
  ReferenceDetector blob(blob_config, 100, 100), tie(tie_config, 100, 100);
  const auto a = blob.detect(bayer.view());
  const auto b = tie.detect(bayer.view());
  ASSERT_EQ(a.size(), 1u);
  ASSERT_EQ(b.size(), 1u);
  EXPECT_EQ(a[0].axis_angle, b[0].axis_angle);
  EXPECT_EQ(a[0].axis_sigma, b[0].axis_sigma);
  EXPECT_LT(axis_difference(b[0].axis_angle, 50.0 * kDeg), 2.0 * kDeg);
}

}  // namespace
}  // namespace dartcatch::rt
