// detect() is hot path: after construction it must not touch the heap. Every global operator
// new of this executable is counted.
#include <gtest/gtest.h>

#include "allocation_counter.hpp"


#include "dartcatch/rt/detector/reference_detector.hpp"
#include "detector_scene.hpp"


namespace dartcatch::rt {
namespace {

TEST(DetectorAllocation, DetectDoesNotAllocate) {
  // Several candidates, noise, and windows of different sizes, so every stage has work.
  test::RgbImage img(200, 150);
  test::paint_grey_texture(img, 8, 4);
  for (int k = 0; k < 6; ++k) img.fill_disc(20 + 32 * k, 40 + 13 * k, 6.0 + k, test::kDartBlue);
  test::add_noise(img, 12, 8);
  const BayerImage frame = test::mosaic(img);
  const BayerView windows[] = {frame.view(), test::window(frame, 40, 30, 101, 77),
                               test::window(frame, 3, 1, 1, 60), test::window(frame, 0, 0, 200, 150)};

  ReferenceDetector detector({}, 200, 150);
  for (const BayerView& w : windows) detector.detect(w);  // warm-up

  // The counter works at all: a vector here must be seen.
  const long before_probe = test::allocation_count();
  { std::vector<int> probe(10); EXPECT_EQ(probe.size(), 10u); }
  EXPECT_GT(test::allocation_count(), before_probe);

  std::size_t found = 0;
  const long before = test::allocation_count();
  for (int k = 0; k < 100; ++k) found += detector.detect(windows[k % 4]).size();
  const long during = test::allocation_count() - before;
  EXPECT_EQ(during, 0);
  EXPECT_GT(found, 100u);  // the calls did real work
}

}  // namespace
}  // namespace dartcatch::rt
