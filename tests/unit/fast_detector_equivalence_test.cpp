// The fast detector is the reference detector, bit for bit (issue 4): for every kernel level
// this binary holds and this CPU runs, forced one by one, the same candidates (doubles compared
// as bit patterns), the same stats and the same filtered plane as rt::ReferenceDetector, over
// thousands of deterministic frames: uniform random bytes, colours on the decision boundaries,
// scenes of blobs and lines, every width across the vector tail lengths, padded rows, odd and
// negative offsets, ROI windows of every class, degenerate images and random configurations.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

#include "dartcatch/drivers/sensor_window.hpp"
#include "dartcatch/rt/detector/fast_detector.hpp"
#include "dartcatch/rt/detector/reference_detector.hpp"
#include "detector_equivalence.hpp"
#include "detector_inputs.hpp"
#include "detector_scene.hpp"

namespace dartcatch::rt {
namespace {

using test::EquivalenceRig;
using test::Noise;
using test::PaddedMosaic;

// Widths 1..kSweepWidth cross every tail length of 32- and 64-byte vectors (and two full 64-byte
// blocks plus a tail).
constexpr int kSweepWidth = 144;

// Colour thresholds wide open so that random bytes give dense masks, candidates and groups.
DetectorConfig permissive_config() {
  DetectorConfig c;
  c.hue_min_deg = 150;
  c.hue_max_deg = 300;
  c.value_min = 20;
  c.value_max = 500;
  c.chroma_min = 8;
  c.min_neighbours = 3;
  c.min_pixels = 3;
  c.leaf_size = 8;
  c.max_candidates = 6;
  return c;
}

// Sensor offsets of parity (px, py), otherwise random: even and odd offsets both occur in every
// sweep, at positions other than the sensor origin.
int offset_with_parity(Noise& noise, int parity) { return 2 * noise.uniform(0, 320) + parity; }

void print_summary(const char* test_name, long frames) {
  std::printf("[%s] %ld frames, each compared at levels: %s\n", test_name, frames,
              test::level_list(test::levels_under_test()).c_str());
}

TEST(FastDetectorEquivalence, EveryCompiledLevelThatRunsHereIsForced) {
  const std::vector<KernelLevel> levels = test::levels_under_test();
  ASSERT_FALSE(levels.empty());
  EXPECT_EQ(levels.front(), KernelLevel::scalar) << "scalar always runs";
  EXPECT_EQ(levels.back(), best_kernel_level());
  for (KernelLevel level : compiled_kernel_levels()) {
    if (!kernel_level_runs_here(level))
      std::printf("compiled but not run on this CPU: %s\n", std::string(kernel_level_name(level)).c_str());
  }
  for (KernelLevel level : levels) {
    const FastDetector detector({}, 64, 48, level);
    EXPECT_EQ(detector.level(), level) << kernel_level_name(level);
    EXPECT_EQ(parse_kernel_level(kernel_level_name(level)), level);
  }
  EquivalenceRig rig({}, 16, 16);
  test::expect_every_level_forced(rig, "EveryCompiledLevelThatRunsHereIsForced");
}

// The comparison itself must be able to fail, or every test below proves nothing.
TEST(FastDetectorEquivalence, ComparisonReportsEveryKindOfDifference) {
  Candidate a{10.25, 20.75, 17, 40, 0.5, 0.0, 0.25, false};
  const Candidate list_a[] = {a, a};
  EXPECT_TRUE(test::candidate_difference(list_a, list_a).empty());

  Candidate b = a;
  b.x = std::nextafter(a.x, 1e9);  // one ulp
  const Candidate list_b[] = {a, b};
  const std::string ulp = test::candidate_difference(list_a, list_b);
  EXPECT_NE(ulp.find("candidate 1"), std::string::npos) << ulp;

  b = a;
  b.cov_xy = -0.0;  // == calls it equal; the bits differ
  ASSERT_TRUE(a == b);
  const Candidate list_signed_zero[] = {a, b};
  EXPECT_FALSE(test::candidate_difference(list_a, list_signed_zero).empty());

  b = a;
  b.axis_angle = std::nextafter(a.axis_angle, 1.0);  // the orientation fields are compared too
  const Candidate list_axis[] = {a, b};
  EXPECT_NE(test::candidate_difference(list_a, list_axis).find("candidate 1"), std::string::npos);
  b = a;
  b.axis_sigma = 0.5;
  const Candidate list_axis_sigma[] = {a, b};
  EXPECT_FALSE(test::candidate_difference(list_a, list_axis_sigma).empty());

  b = a;
  b.clipped = true;
  const Candidate list_clipped[] = {b, a};
  EXPECT_NE(test::candidate_difference(list_a, list_clipped).find("candidate 0"), std::string::npos);

  const std::string count = test::candidate_difference(list_a, std::span<const Candidate>(list_a, 1));
  EXPECT_NE(count.find("count"), std::string::npos) << count;
  EXPECT_FALSE(test::candidate_difference({}, std::span<const Candidate>(list_a, 1)).empty());

  DetectorStats s{5, 3, 1, false}, t = s;
  EXPECT_TRUE(test::stats_difference(s, t).empty());
  t.truncated = true;
  EXPECT_FALSE(test::stats_difference(s, t).empty());

  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(test::same_bits(nan, nan));
  EXPECT_FALSE(test::same_bits(0.0, -0.0));

  // Planes and whole outputs: a reference that saw a blob against a fast detector that saw a
  // grey frame of the same size must differ in candidates, stats and the plane.
  test::RgbImage blob(40, 30, test::Rgb{100, 100, 100});
  blob.fill_disc(20, 15, 6, test::kDartBlue);
  const BayerImage with_blob = test::mosaic(blob);
  const BayerImage grey = test::mosaic(test::RgbImage(40, 30, test::Rgb{100, 100, 100}));
  ReferenceDetector reference({}, 40, 30);
  const auto expected = reference.detect(with_blob.view());
  ASSERT_EQ(expected.size(), 1u);
  for (KernelLevel level : test::levels_under_test()) {
    FastDetector fast({}, 40, 30, level);
    const auto found = fast.detect(grey.view());
    const std::string difference = test::output_difference(reference, expected, fast, found);
    EXPECT_NE(difference.find("candidate count"), std::string::npos) << difference;
    EXPECT_NE(difference.find("stats"), std::string::npos) << difference;
    EXPECT_NE(difference.find("filtered plane pixel"), std::string::npos) << difference;
    EXPECT_FALSE(test::plane_difference(reference, fast).empty());
    // And the same frame on both sides agrees (the helper is not stuck on "different").
    const auto again = fast.detect(with_blob.view());
    EXPECT_EQ(test::output_difference(reference, expected, fast, again), "") << kernel_level_name(level);
  }
}

TEST(FastDetectorEquivalence, UniformRandomBytesAtEveryWidth) {
  const int heights[] = {1, 2, 3, 4, 5, 8, 19, 34};
  long frames = 0;
  for (const DetectorConfig& config : {DetectorConfig{}, permissive_config()}) {
    for (int w = 1; w <= kSweepWidth; ++w) {
      // Constructed at exactly the widest frame it sees, so a buffer overrun at the last column
      // would land outside the detector's own buffers.
      EquivalenceRig rig(config, w, 34);
      for (int h : heights) {
        for (int parity = 0; parity < 4; ++parity) {
          const std::uint64_t seed = static_cast<std::uint64_t>(w) * 1000003u + static_cast<std::uint64_t>(h) * 101u +
                                     static_cast<std::uint64_t>(parity) + (config.chroma_min == 8 ? 7u : 0u);
          Noise noise(seed);
          const int padding = noise.uniform(0, 2) == 0 ? 0 : noise.uniform(1, 70);
          PaddedMosaic frame(w, h, padding, noise);
          test::fill_uniform(frame, noise);
          const BayerView view = frame.view(offset_with_parity(noise, parity & 1), offset_with_parity(noise, parity >> 1));
          EXPECT_TRUE(rig.check(view, "uniform random bytes", seed));
          ++frames;
          if (rig.gave_up()) return;
        }
      }
    }
  }
  print_summary("UniformRandomBytesAtEveryWidth", frames);
}

// Every height at a few widths (the vector tails' edges, the 64-bit words of the packed plane,
// wider than any sweep above), so that row-wise fusion and the rolling mask rows meet every
// plane height.
TEST(FastDetectorEquivalence, UniformRandomBytesAtEveryHeight) {
  long frames = 0;
  for (int w : {2, 3, 33, 64, 65, 66, 129, 255, 257, 513, 656, 657}) {
    EquivalenceRig rig(permissive_config(), w, 70);
    for (int h = 1; h <= 70; ++h) {
      const std::uint64_t seed = 77000000u + static_cast<std::uint64_t>(w) * 100u + static_cast<std::uint64_t>(h);
      Noise noise(seed);
      PaddedMosaic frame(w, h, noise.uniform(0, 1) * noise.uniform(1, 40), noise);
      test::fill_uniform(frame, noise);
      EXPECT_TRUE(rig.check(frame.view(noise.uniform(0, 9), noise.uniform(0, 9)), "uniform random bytes", seed));
      ++frames;
      if (rig.gave_up()) return;
    }
  }
  print_summary("UniformRandomBytesAtEveryHeight", frames);
}

// The generator must really land on the thresholds, or the boundary sweep below is just more
// random frames.
TEST(FastDetectorEquivalence, BoundaryColoursLandExactlyOnEveryThreshold) {
  DetectorConfig wide;
  wide.hue_min_deg = 50;
  wide.hue_max_deg = 200;
  wide.value_min = 0;
  wide.value_max = 510;
  wide.chroma_min = 1;
  for (const DetectorConfig& config : {DetectorConfig{}, wide}) {
    test::BoundaryColours colours(config);
    Noise noise(99);
    int hue_min = 0, hue_max = 0, value_min = 0, value_max = 0, chroma = 0, tie_rg = 0, tie_gb = 0, tie_rb = 0;
    for (int k = 0; k < 20000; ++k) {
      const test::SiteColour s = colours.next(noise);
      const test::WindowColour2 c{2 * s.r, s.g_on_r_row + s.g_on_b_row, 2 * s.b};
      const test::CriterionTerms t = test::criterion_terms(c);
      if (t.chroma > 0 && t.hue_numerator == config.hue_min_deg * t.chroma) ++hue_min;
      if (t.chroma > 0 && t.hue_numerator == config.hue_max_deg * t.chroma) ++hue_max;
      value_min += t.max == config.value_min;
      value_max += t.max == config.value_max;
      chroma += t.chroma == config.chroma_min;
      tie_rg += t.chroma > 0 && c.r2 == t.max && c.g2 == t.max;
      tie_gb += t.chroma > 0 && c.g2 == t.max && c.b2 == t.max;
      tie_rb += t.chroma > 0 && c.r2 == t.max && c.b2 == t.max;
    }
    std::printf("hue config %d..%d: on hue_min %d, hue_max %d, value_min %d, value_max %d, chroma_min %d, "
                "max ties R=G %d G=B %d R=B %d of 20000\n",
                config.hue_min_deg, config.hue_max_deg, hue_min, hue_max, value_min, value_max, chroma, tie_rg, tie_gb,
                tie_rb);
    EXPECT_GT(hue_min, 200);
    EXPECT_GT(hue_max, 200);
    if (config.value_min > 0) {
      EXPECT_GT(value_min, 100);
    }
    EXPECT_GT(value_max, 100);
    EXPECT_GT(chroma, 100);
    EXPECT_GT(tie_rg, 50);
    EXPECT_GT(tie_gb, 50);
    EXPECT_GT(tie_rb, 50);
  }
}

TEST(FastDetectorEquivalence, BoundaryColoursAtEveryWidth) {
  const int heights[] = {2, 3, 6, 13, 24};
  long frames = 0;
  for (int variant = 0; variant < 3; ++variant) {
    for (int w = 1; w <= kSweepWidth; ++w) {
      const std::uint64_t config_seed = 5000u + static_cast<std::uint64_t>(w) * 7u + static_cast<std::uint64_t>(variant);
      Noise config_noise(config_seed);
      // Variant 0: the default thresholds; variants 1, 2: random ones (every field).
      const DetectorConfig config = variant == 0 ? DetectorConfig{} : test::random_config(config_noise, true);
      EquivalenceRig rig(config, w, 24);
      test::BoundaryColours colours(config);
      for (int h : heights) {
        for (int parity = 0; parity < 4; parity += variant == 0 ? 1 : 3) {
          const std::uint64_t seed = config_seed * 131u + static_cast<std::uint64_t>(h) * 4u + static_cast<std::uint64_t>(parity);
          Noise noise(seed);
          const int padding = noise.uniform(0, 3) == 0 ? 0 : noise.uniform(1, 70);
          PaddedMosaic frame(w, h, padding, noise);
          const int ox = offset_with_parity(noise, parity & 1), oy = offset_with_parity(noise, parity >> 1);
          test::fill_boundary_cells(frame, ox, oy, colours, noise.uniform(2, 6), noise);
          EXPECT_TRUE(rig.check(frame.view(ox, oy), "boundary colours", seed));
          ++frames;
          if (rig.gave_up()) return;
        }
      }
    }
  }
  print_summary("BoundaryColoursAtEveryWidth", frames);
}

// Larger boundary frames, so that the boundary colours also meet the 3x3 filter, the leaves and
// the candidate order in quantity.
TEST(FastDetectorEquivalence, BoundaryColoursOnLargerFrames) {
  long frames = 0;
  for (std::uint64_t seed = 1; seed <= 60; ++seed) {
    Noise noise(seed * 7919u);
    const DetectorConfig config = seed % 3 == 0 ? DetectorConfig{} : test::random_config(noise, false);
    const int w = noise.uniform(100, 330), h = noise.uniform(40, 250);
    EquivalenceRig rig(config, w + noise.uniform(0, 20), h + noise.uniform(0, 20));
    test::BoundaryColours colours(config);
    PaddedMosaic frame(w, h, noise.uniform(0, 1) * noise.uniform(1, 64), noise);
    const int ox = noise.uniform(0, 300), oy = noise.uniform(0, 200);
    test::fill_boundary_cells(frame, ox, oy, colours, noise.uniform(2, 12), noise);
    EXPECT_TRUE(rig.check(frame.view(ox, oy), "boundary colours, large", seed));
    ++frames;
    if (rig.gave_up()) return;
  }
  print_summary("BoundaryColoursOnLargerFrames", frames);
}

TEST(FastDetectorEquivalence, ScenesOfBlobsAndLines) {
  long frames = 0, with_candidates = 0, with_clipped = 0;
  for (std::uint64_t seed = 1; seed <= 400; ++seed) {
    Noise noise(seed * 104729u);
    test::SceneOptions options;
    options.blobs = noise.uniform(0, 12);
    options.lines = noise.uniform(0, 3);
    options.max_radius = noise.uniform(20, 160) / 10.0;
    options.noise_amplitude = noise.uniform(0, 20);
    options.texture_block = noise.uniform(1, 16);
    const int w = noise.uniform(2, 220), h = noise.uniform(2, 160);
    const DetectorConfig config = seed % 2 == 0 ? DetectorConfig{} : test::random_config(noise, w * h < 20000);
    const int ox = noise.uniform(0, 400), oy = noise.uniform(0, 300);
    const BayerImage image = test::mosaic(test::random_scene(w, h, options, seed), ox, oy);
    PaddedMosaic frame(image, noise.uniform(0, 1) * noise.uniform(1, 80), noise);
    EquivalenceRig rig(config, w + noise.uniform(0, 1) * noise.uniform(0, 50), h + noise.uniform(0, 1) * noise.uniform(0, 50));
    const BayerView view = frame.view(ox, oy);
    EXPECT_TRUE(rig.check(view, "scene of blobs and lines", seed));
    ++frames;
    if (rig.gave_up()) return;
    const auto found = rig.fast().front().detect(view);
    with_candidates += found.empty() ? 0 : 1;
    for (const Candidate& c : found) with_clipped += c.clipped ? 1 : 0;
  }
  print_summary("ScenesOfBlobsAndLines", frames);
  std::printf("  %ld frames with candidates, %ld clipped candidates\n", with_candidates, with_clipped);
  EXPECT_GT(with_candidates, 200) << "the scenes must exercise the candidate stages";
  EXPECT_GT(with_clipped, 20) << "blobs touching the borders must occur";
}

TEST(FastDetectorEquivalence, FullSensorFrames) {
  constexpr int kW = 656, kH = 490;
  EquivalenceRig rig({}, kW, kH);
  test::expect_every_level_forced(rig, "FullSensorFrames");
  EquivalenceRig tie_rig([] { DetectorConfig c; c.position = CandidatePosition::tie_centroid; return c; }(), kW, kH);
  long frames = 0;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    Noise noise(seed * 31337u);
    test::SceneOptions options;
    options.blobs = noise.uniform(1, 10);
    options.lines = noise.uniform(0, 2);
    options.max_radius = 14.0;
    options.noise_amplitude = noise.uniform(3, 16);
    const int ox = seed % 2 == 0 ? 0 : 1, oy = seed % 3 == 0 ? 1 : 0;
    const BayerImage image = test::mosaic(test::random_scene(kW, kH, options, seed), ox, oy);
    PaddedMosaic padded(image, seed % 2 == 0 ? 0 : 48, noise);
    for (EquivalenceRig* r : {&rig, &tie_rig}) {
      EXPECT_TRUE(r->check(image.view(), "full frame", seed));
      EXPECT_TRUE(r->check(padded.view(ox, oy), "full frame, padded rows", seed));
      frames += 2;
      if (r->gave_up()) return;
    }
  }
  print_summary("FullSensorFrames", frames);
}

TEST(FastDetectorEquivalence, ManyBlobsReachTheCandidateAndLeafCapacities) {
  // A grid of separate discs: more candidates than max_candidates.
  test::RgbImage grid(300, 200);
  test::paint_grey_texture(grid, 8, 3);
  for (int gy = 0; gy < 6; ++gy)
    for (int gx = 0; gx < 9; ++gx) grid.fill_disc(16 + 33 * gx + gy, 16 + 32 * gy + 0.5 * gx, 3.0 + (gx + gy) % 5, test::kDartBlue);
  test::add_noise(grid, 8, 4);
  const BayerImage grid_frame = test::mosaic(grid, 2, 2);
  for (int max_candidates : {0, 1, 4, 53, 54, 55, 2000}) {
    DetectorConfig config;
    config.max_candidates = max_candidates;
    EquivalenceRig rig(config, 300, 200);
    EXPECT_TRUE(rig.check(grid_frame.view(), "grid of discs", static_cast<std::uint64_t>(max_candidates)));
    if (max_candidates <= 4) {
      EXPECT_TRUE(rig.reference().stats().truncated) << "max_candidates truncation reached";
    }
  }
  // Small leaves over many blobs: more than kMaxLeaves leaves.
  for (int leaf_size : {1, 2}) {
    DetectorConfig config;
    config.leaf_size = leaf_size;
    config.min_pixels = 1;
    EquivalenceRig rig(config, 300, 200);
    EXPECT_TRUE(rig.check(grid_frame.view(), "grid of discs, small leaves", static_cast<std::uint64_t>(leaf_size)));
    EXPECT_EQ(rig.reference().stats().regions, ReferenceDetector::kMaxLeaves) << "leaf capacity reached";
    EXPECT_TRUE(rig.reference().stats().truncated);
  }
}

TEST(FastDetectorEquivalence, FramesEntirelyDartBlue) {
  const test::Rgb blue = test::kDartBlue;
  EquivalenceRig rig({}, 656, 490);
  DetectorConfig ties;
  ties.position = CandidatePosition::tie_centroid;
  EquivalenceRig tie_rig(ties, 656, 490);
  for (EquivalenceRig* r : {&rig, &tie_rig}) {
    const BayerImage full = test::mosaic(test::RgbImage(656, 490, blue));
    EXPECT_TRUE(r->check(full.view(), "entirely dart blue, full frame", 0));
    ASSERT_FALSE(r->reference().stats().filtered_pixels == 0);
    EXPECT_TRUE(r->reference().stats().truncated) << "the whole plane makes more than kMaxLeaves leaves";
    for (int w = 2; w <= 70; w += 1) {
      for (int h : {2, 3, 4, 9, 31}) {
        const BayerImage small = test::mosaic(test::RgbImage(w, h, blue), w % 2, h % 2);
        EXPECT_TRUE(r->check(small.view(), "entirely dart blue", static_cast<std::uint64_t>(w * 100 + h)));
        if (r->gave_up()) return;
      }
    }
  }
}

// Padding bytes are garbage that must never matter: the same pixels with other garbage give
// the same answer (and the reference's).
TEST(FastDetectorEquivalence, RowPaddingGarbageDoesNotMatter) {
  Noise noise(4242);
  test::SceneOptions options;
  options.blobs = 6;
  for (int w : {31, 32, 33, 63, 64, 65, 97, 127, 128, 129, 200}) {
    const BayerImage image = test::mosaic(test::random_scene(w, 60, options, static_cast<std::uint64_t>(w)), 1, 0);
    PaddedMosaic frame(image, 67, noise);
    EquivalenceRig rig({}, w, 60);
    for (FastDetector& fast : rig.fast()) {
      const auto first = fast.detect(frame.view(1, 0));
      const std::vector<Candidate> before(first.begin(), first.end());
      const DetectorStats stats_before = fast.stats();
      frame.refill_padding(noise);
      const auto second = fast.detect(frame.view(1, 0));
      EXPECT_EQ(test::candidate_difference(before, second), "") << kernel_level_name(fast.level()) << " width " << w;
      EXPECT_EQ(test::stats_difference(stats_before, fast.stats()), "") << kernel_level_name(fast.level());
    }
    for (int k = 0; k < 3; ++k) {
      frame.refill_padding(noise);
      EXPECT_TRUE(rig.check(frame.view(1, 0), "padding garbage", static_cast<std::uint64_t>(w)));
    }
  }
}

struct Roi {
  int x, y, w, h;
  const char* what;
};

// Every ROI class on a sensor frame read whole and as a partial readout; through
// detect(view, SensorWindow) and through a sub-view carrying the sensor offsets.
TEST(FastDetectorEquivalence, RoiWindowsOfEveryClass) {
  constexpr int kW = 240, kH = 180;
  test::RgbImage scene(kW, kH);
  test::paint_grey_texture(scene, 8, 21);
  scene.fill_disc(120.3, 90.6, 10.0, test::kDartBlue);
  scene.fill_disc(3.0, 4.0, 8.0, test::kDartBlue);      // top-left corner
  scene.fill_disc(236.0, 176.5, 8.0, test::kDartBlue);  // bottom-right corner
  scene.fill_disc(238.0, 20.0, 7.0, test::kDartBlue);   // right border
  scene.fill_disc(60.0, 178.0, 7.0, test::kDartBlue);   // bottom border
  test::fill_segment(scene, 30, 60, 90, 140, 3.0, test::kDartBlue);
  test::add_noise(scene, 10, 22);
  const BayerImage sensor = test::mosaic(scene);

  const Roi rois[] = {
      {100, 70, 64, 64, "even offsets"},       {101, 71, 64, 64, "odd offsets"},
      {100, 71, 63, 61, "odd width, height"},  {99, 70, 41, 38, "odd x"},
      {0, 0, 50, 40, "top-left corner"},       {kW - 50, 0, 50, 40, "top-right corner"},
      {0, kH - 40, 50, 40, "bottom-left"},     {kW - 51, kH - 39, 51, 39, "bottom-right"},
      {0, 60, 40, 50, "left border"},          {kW - 33, 60, 33, 50, "right border"},
      {90, 0, 61, 35, "top border"},           {90, kH - 35, 61, 35, "bottom border"},
      {-20, 50, 60, 40, "clipped left"},       {kW - 30, 50, 60, 41, "clipped right"},
      {90, -17, 40, 50, "clipped top"},        {90, kH - 25, 40, 60, "clipped bottom"},
      {-9, -7, 40, 40, "clipped corner"},      {kW - 21, kH - 19, 40, 40, "clipped far corner"},
      {-10, -10, kW + 20, kH + 20, "larger than the image"},
      {120, 40, 1, 100, "1-pixel-wide strip"}, {60, 90, 150, 1, "1-pixel-high strip"},
      {119, 40, 2, 100, "2-pixel-wide strip"}, {60, 89, 150, 2, "2-pixel-high strip"},
      {113, 83, 3, 17, "3-pixel-wide strip"},  {120, 90, 1, 1, "1x1"},
      {120, 90, 2, 2, "2x2"},                  {120, 90, 0, 0, "empty"},
      {120, 90, 0, 30, "zero width"},          {120, 90, 30, -4, "negative height"},
      {kW, 0, 30, 30, "outside right"},        {0, kH, 30, 30, "outside bottom"},
      {-30, 0, 30, 30, "outside left"},        {0, -30, 30, 30, "outside top"},
      {0, 0, kW, kH, "the whole image"},
  };
  const BayerImage readout = [&] {
    // A partial readout at an odd-free sensor offset: the same content's sub-block.
    BayerImage out(160, 120, 60, 40);
    for (int y = 0; y < 120; ++y)
      for (int x = 0; x < 160; ++x) out.at(x, y) = sensor.at(x + 60, y + 40);
    return out;
  }();

  EquivalenceRig rig({}, kW, kH);
  test::expect_every_level_forced(rig, "RoiWindowsOfEveryClass");
  long frames = 0;
  for (const BayerImage* image : {&sensor, &readout}) {
    for (const Roi& r : rois) {
      EXPECT_TRUE(rig.check(image->view(), SensorWindow{r.x, r.y, r.w, r.h}, r.what, 0));
      // The same ROI as a sub-view with sensor offsets (where it lies inside the image).
      const BayerView cropped = crop(image->view(), SensorWindow{r.x, r.y, r.w, r.h});
      if (cropped.data != nullptr) {
        const BayerView sub = test::window(*image, cropped.offset_x - image->offset_x, cropped.offset_y - image->offset_y,
                                           cropped.width, cropped.height);
        EXPECT_TRUE(rig.check(sub, r.what, 1));
      }
      frames += 2;
    }
  }
  // Random windows anywhere around the image, any size.
  Noise noise(777);
  for (int k = 0; k < 600; ++k) {
    const SensorWindow window{noise.uniform(-30, kW + 10), noise.uniform(-30, kH + 10), noise.uniform(-2, 140),
                              noise.uniform(-2, 110)};
    EXPECT_TRUE(rig.check(sensor.view(), window, "random window", static_cast<std::uint64_t>(k)));
    ++frames;
    if (rig.gave_up()) return;
  }
  // A window larger than the construction size: truncated and no candidates, like the reference.
  EquivalenceRig small_rig({}, 64, 48);
  for (const Roi& r : {Roi{90, 60, 65, 48, "one column too wide"}, Roi{90, 60, 64, 49, "one row too high"},
                       Roi{0, 0, kW, kH, "the whole image"}, Roi{90, 60, 64, 48, "exactly the construction size"}}) {
    EXPECT_TRUE(small_rig.check(sensor.view(), SensorWindow{r.x, r.y, r.w, r.h}, r.what, 2));
    const bool too_large = r.w > 64 || r.h > 48;
    EXPECT_EQ(small_rig.reference().stats().truncated, too_large) << r.what;
  }
  print_summary("RoiWindowsOfEveryClass", frames);
}

TEST(FastDetectorEquivalence, DegenerateImages) {
  const BayerImage frame = test::mosaic(test::RgbImage(80, 60, test::kDartBlue));
  EquivalenceRig rig({}, 64, 48);
  const BayerView whole = frame.view();
  auto sub = [&](int w, int h) { return test::window(frame, 4, 6, w, h); };
  const BayerView views[] = {
      BayerView{},                                   // 0x0, null data
      BayerView{nullptr, 10, 10, 10, 0, 0},          // a size but no data
      BayerView{nullptr, 100, 100, 100, 0, 0},       // no data and larger than the construction size
      BayerView{frame.pixels.data(), 0, 0, 80, 0, 0},  // data but 0x0
      sub(1, 1), sub(1, 2), sub(2, 1), sub(1, 40), sub(40, 1), sub(2, 2), sub(2, 3), sub(3, 2),
      sub(64, 48),                                   // exactly the construction size
      sub(65, 48), sub(64, 49), whole,               // larger: truncated
      sub(33, 17),                                   // and still fine afterwards
  };
  int k = 0;
  for (const BayerView& v : views) {
    EXPECT_TRUE(rig.check(v, "degenerate image", static_cast<std::uint64_t>(k++)));
    for (const FastDetector& fast : rig.fast()) {
      if (v.width < 2 || v.height < 2 || v.data == nullptr) {
        EXPECT_EQ(fast.plane_width() * fast.plane_height(), 0);
      }
    }
  }
  // A detector constructed for nothing at all.
  EquivalenceRig empty_rig({}, 0, 0);
  EXPECT_TRUE(empty_rig.check(BayerView{}, "0x0 detector, 0x0 image", 0));
  EXPECT_TRUE(empty_rig.check(sub(2, 2), "0x0 detector, 2x2 image", 0));
  EXPECT_TRUE(empty_rig.reference().stats().truncated);
}

// Offsets are sensor coordinates: any parity, far from the origin, even negative (docs: two's
// complement &).
TEST(FastDetectorEquivalence, NegativeAndLargeOffsets) {
  test::SceneOptions options;
  options.blobs = 5;
  long frames = 0;
  for (int ox : {-7, -2, -1, 0, 1, 1001, 100000}) {
    for (int oy : {-3, -2, 0, 1, 4097}) {
      const std::uint64_t seed = static_cast<std::uint64_t>((ox + 10) * 31 + oy + 5);
      const BayerImage image = test::mosaic(test::random_scene(90, 70, options, seed), ox, oy);
      EquivalenceRig rig({}, 90, 70);
      EXPECT_TRUE(rig.check(image.view(), "offset scene", seed));
      EXPECT_TRUE(rig.check(image.view(), SensorWindow{ox + 11, oy + 7, 45, 39}, "offset scene, ROI", seed));
      frames += 2;
      if (rig.gave_up()) return;
    }
  }
  print_summary("NegativeAndLargeOffsets", frames);
}

TEST(FastDetectorEquivalence, RandomConfigurationsOnScenes) {
  long frames = 0;
  for (std::uint64_t seed = 1; seed <= 250; ++seed) {
    Noise noise(seed * 15485863u);
    const DetectorConfig config = test::random_config(noise, true);
    test::SceneOptions options;
    options.blobs = noise.uniform(1, 8);
    options.lines = noise.uniform(0, 2);
    options.noise_amplitude = noise.uniform(0, 30);
    const int w = noise.uniform(20, 130), h = noise.uniform(10, 100);
    const int ox = noise.uniform(0, 50), oy = noise.uniform(0, 50);
    const BayerImage image = test::mosaic(test::random_scene(w, h, options, seed + 900), ox, oy);
    EquivalenceRig rig(config, w, h);
    EXPECT_TRUE(rig.check(image.view(), "random configuration, scene", seed));
    ++frames;
    if (rig.gave_up()) return;
  }
  print_summary("RandomConfigurationsOnScenes", frames);
}

// One instance over frames of changing size and content must behave like a fresh reference on
// each: nothing of a wide frame may survive into a narrow one.
TEST(FastDetectorEquivalence, OneInstanceAcrossFramesOfChangingSize) {
  constexpr int kW = 656, kH = 490;
  std::vector<BayerImage> frames;
  test::SceneOptions options;
  options.blobs = 8;
  frames.push_back(test::mosaic(test::RgbImage(kW, kH, test::kDartBlue)));
  frames.push_back(test::mosaic(test::random_scene(7, 5, options, 1), 1, 1));
  frames.push_back(test::mosaic(test::random_scene(kW, kH, options, 2)));
  frames.push_back(test::mosaic(test::random_scene(3, 200, options, 3)));
  frames.push_back(test::mosaic(test::RgbImage(kW, 40, test::kDartBlue), 0, 1));
  frames.push_back(test::mosaic(test::random_scene(140, 2, options, 4)));
  frames.push_back(test::mosaic(test::RgbImage(kW, kH, test::Rgb{90, 90, 90})));
  frames.push_back(test::mosaic(test::random_scene(33, 17, options, 5), 3, 0));
  frames.push_back(test::mosaic(test::RgbImage(20, 20, test::kDartBlue)));
  Noise noise(55);
  for (int k = 0; k < 30; ++k) {
    const int w = noise.uniform(1, 300), h = noise.uniform(1, 200);
    frames.push_back(test::mosaic(test::random_scene(w, h, options, static_cast<std::uint64_t>(100 + k)),
                                  noise.uniform(0, 9), noise.uniform(0, 9)));
  }
  for (const DetectorConfig& config : {DetectorConfig{}, permissive_config()}) {
    for (KernelLevel level : test::levels_under_test()) {
      FastDetector fast(config, kW, kH, level);
      ASSERT_EQ(fast.level(), level);
      for (int pass = 0; pass < 2; ++pass) {
        for (std::size_t k = 0; k < frames.size(); ++k) {
          ReferenceDetector fresh(config, kW, kH);
          const auto expected = fresh.detect(frames[k].view());
          const auto found = fast.detect(frames[k].view());
          EXPECT_EQ(test::output_difference(fresh, expected, fast, found), "")
              << "level " << kernel_level_name(level) << ", reused instance, pass " << pass << ", frame " << k << " "
              << test::describe(frames[k].view()) << ", config " << test::describe(config);
        }
      }
    }
  }
}

// Two instances used alternately (as two cameras on one worker would): neither sees the
// other's state, and each one's candidate span stays valid until its own next call.
TEST(FastDetectorEquivalence, InterleavedInstancesShareNothing) {
  test::SceneOptions options;
  options.blobs = 6;
  for (KernelLevel level : test::levels_under_test()) {
    FastDetector a({}, 200, 150, level), b(permissive_config(), 200, 150, level);
    ReferenceDetector ref_a({}, 200, 150), ref_b(permissive_config(), 200, 150);
    for (std::uint64_t seed = 1; seed <= 30; ++seed) {
      const BayerImage frame_a = test::mosaic(test::random_scene(200, 150, options, seed), 0, 0);
      const BayerImage frame_b = test::mosaic(test::random_scene(90 + static_cast<int>(seed), 70, options, seed + 50), 1, 1);
      const auto found_a = a.detect(frame_a.view());
      const std::vector<Candidate> copy_a(found_a.begin(), found_a.end());
      const DetectorStats stats_a = a.stats();
      const auto found_b = b.detect(frame_b.view());
      EXPECT_EQ(test::candidate_difference(copy_a, found_a), "") << "b's detect() changed a's candidates";
      EXPECT_EQ(test::stats_difference(stats_a, a.stats()), "");
      const auto expected_a = ref_a.detect(frame_a.view());
      const auto expected_b = ref_b.detect(frame_b.view());
      EXPECT_EQ(test::output_difference(ref_a, expected_a, a, found_a), "")
          << kernel_level_name(level) << " instance a, seed " << seed;
      EXPECT_EQ(test::output_difference(ref_b, expected_b, b, found_b), "")
          << kernel_level_name(level) << " instance b, seed " << seed;
    }
  }
}

TEST(FastDetectorEquivalence, MovedDetectorKeepsWorking) {
  test::SceneOptions options;
  options.blobs = 5;
  const BayerImage frame = test::mosaic(test::random_scene(120, 90, options, 8));
  ReferenceDetector reference({}, 120, 90);
  const auto expected = reference.detect(frame.view());
  for (KernelLevel level : test::levels_under_test()) {
    FastDetector original({}, 120, 90, level);
    original.detect(frame.view());
    FastDetector moved(std::move(original));
    EXPECT_EQ(moved.level(), level);
    const auto found = moved.detect(frame.view());
    EXPECT_EQ(test::output_difference(reference, expected, moved, found), "") << kernel_level_name(level);
    FastDetector assigned({}, 16, 16, KernelLevel::scalar);
    assigned = std::move(moved);
    EXPECT_EQ(assigned.level(), level);
    const auto again = assigned.detect(frame.view());
    EXPECT_EQ(test::output_difference(reference, expected, assigned, again), "") << kernel_level_name(level);
  }
}

}  // namespace
}  // namespace dartcatch::rt
