// The reference detector is a pure function of (config, window): instances and repeated calls
// agree exactly, and nothing leaks from one frame into the next.
#include <gtest/gtest.h>

#include <vector>

#include "dartcatch/rt/detector/reference_detector.hpp"
#include "detector_scene.hpp"

namespace dartcatch::rt {
namespace {

BayerImage busy_frame(std::uint64_t seed) {
  test::RgbImage img(256, 192);
  test::paint_grey_texture(img, 8, seed);
  img.fill_disc(80.4, 90.7, 12.0, test::kDartBlue);
  img.fill_disc(190.0, 50.5, 7.0, test::kDartBlue);
  img.fill_rect(150, 130, 200, 170, test::Rgb{60, 40, 170});
  test::add_noise(img, 12, seed + 1);
  return test::mosaic(img, 2, 4);
}

struct Result {
  std::vector<Candidate> candidates;
  DetectorStats stats;
  std::vector<std::uint8_t> mask, filtered;
};

Result run(ReferenceDetector& detector, const BayerImage& frame) {
  const auto found = detector.detect(frame.view());
  return {{found.begin(), found.end()}, detector.stats(),
          {detector.dart_mask().begin(), detector.dart_mask().end()},
          {detector.filtered_mask().begin(), detector.filtered_mask().end()}};
}

void expect_same(const Result& a, const Result& b) {
  EXPECT_EQ(a.candidates, b.candidates);  // exact, doubles included
  EXPECT_EQ(a.stats.dart_pixels, b.stats.dart_pixels);
  EXPECT_EQ(a.stats.filtered_pixels, b.stats.filtered_pixels);
  EXPECT_EQ(a.stats.regions, b.stats.regions);
  EXPECT_EQ(a.stats.truncated, b.stats.truncated);
  EXPECT_EQ(a.mask, b.mask);
  EXPECT_EQ(a.filtered, b.filtered);
}

TEST(DetectorDeterminism, InstancesAndRepeatedCallsAgree) {
  const BayerImage frame = busy_frame(1);
  const BayerImage other = busy_frame(2);
  ReferenceDetector first({}, 256, 192);
  ReferenceDetector second({}, 300, 200);  // a larger construction size changes nothing

  const Result reference = run(first, frame);
  ASSERT_EQ(reference.candidates.size(), 2u);
  expect_same(run(second, frame), reference);
  expect_same(run(first, frame), reference);
  run(first, other);  // a different frame in between must leave no trace
  expect_same(run(first, frame), reference);
}

}  // namespace
}  // namespace dartcatch::rt
