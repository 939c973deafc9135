// FastDetector::detect is hot path: after construction it must not touch the heap, at any
// kernel level, on full frames, partial-readout windows and ROI calls alike. Every global
// operator new of this executable is counted.
#include <gtest/gtest.h>

#include "allocation_counter.hpp"

#include <cstdio>
#include <vector>

#include "dartcatch/drivers/sensor_window.hpp"
#include "dartcatch/rt/detector/fast_detector.hpp"
#include "detector_equivalence.hpp"
#include "detector_scene.hpp"

namespace dartcatch::rt {
namespace {

constexpr int kW = 656, kH = 490;

BayerImage busy_sensor_frame() {
  // Many candidates, lines, noise and texture, so every stage (and the candidate truncation)
  // has work.
  test::RgbImage img(kW, kH);
  test::paint_grey_texture(img, 8, 4);
  for (int k = 0; k < 14; ++k) img.fill_disc(30 + 45 * k, 40 + 31 * k, 4.0 + k % 7, test::kDartBlue);
  img.fill_disc(2.0, 3.0, 9.0, test::kDartBlue);  // against a corner
  img.fill_rect(600, 0, kW, 60, test::kDartBlue);
  test::add_noise(img, 12, 8);
  return test::mosaic(img);
}

TEST(FastDetectorAllocation, DetectAllocatesNothingAfterConstructionAtEveryLevel) {
  const BayerImage frame = busy_sensor_frame();
  const BayerImage blue = test::mosaic(test::RgbImage(kW, kH, test::kDartBlue));  // leaf capacity
  const BayerView views[] = {frame.view(), blue.view(), test::window(frame, 40, 30, 101, 77),
                             test::window(frame, 3, 1, 1, 60), test::window(frame, 200, 201, 128, 128),
                             BayerView{}};
  const SensorWindow rois[] = {{100, 80, 128, 128}, {101, 81, 63, 65}, {-20, -10, 80, 70},
                               {kW - 30, kH - 20, 90, 90}, {kW + 5, 0, 10, 10}, {5, 5, 1, 1}};

  // The counter works at all: a vector here must be seen.
  const long before_probe = test::allocation_count();
  { std::vector<int> probe(10); EXPECT_EQ(probe.size(), 10u); }
  EXPECT_GT(test::allocation_count(), before_probe);

  for (KernelLevel level : test::levels_under_test()) {
    for (const DetectorConfig& config : {DetectorConfig{}, [] {
           DetectorConfig c;
           c.position = CandidatePosition::tie_centroid;
           c.max_candidates = 2000;
           c.leaf_size = 4;
           return c;
         }()}) {
      FastDetector detector(config, kW, kH, level);
      ASSERT_EQ(detector.level(), level);
      // A smaller detector too: windows larger than it take the truncated path.
      FastDetector small(config, 64, 48, level);
      for (const BayerView& v : views) {  // warm-up
        detector.detect(v);
        small.detect(v);
      }
      for (const SensorWindow& w : rois) {
        detector.detect(frame.view(), w);
        small.detect(frame.view(), w);
      }

      std::size_t found = 0;
      const long before = test::allocation_count();
      for (int k = 0; k < 12; ++k) {
        found += detector.detect(views[k % 6]).size();
        found += detector.detect(frame.view(), rois[k % 6]).size();
        found += small.detect(views[k % 6]).size();
        found += small.detect(frame.view(), rois[k % 6]).size();
      }
      const long during = test::allocation_count() - before;
      EXPECT_EQ(during, 0) << "level " << kernel_level_name(level);
      EXPECT_GT(found, 24u) << "the calls did real work";
    }
  }
  std::printf("levels tested: %s\n", test::level_list(test::levels_under_test()).c_str());
}

}  // namespace
}  // namespace dartcatch::rt
