#pragma once
// Compares a FastDetector with the ReferenceDetector (the specification, docs/detector.md) on the
// same window: candidates bit for bit, stats, and the filtered plane pixel by pixel. On a
// mismatch the message names the kernel level, the window (size, offsets, stride), the input
// class and seed, and the first difference, so a failure can be replayed.
#include <gtest/gtest.h>

#include <bit>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <span>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "dartcatch/drivers/sensor_window.hpp"
#include "dartcatch/rt/detector/fast_detector.hpp"
#include "dartcatch/rt/detector/reference_detector.hpp"

namespace dartcatch::test {

// Every level this binary holds and this CPU runs: the levels a test must force.
inline std::vector<rt::KernelLevel> levels_under_test() {
  std::vector<rt::KernelLevel> out;
  for (rt::KernelLevel level : rt::compiled_kernel_levels())
    if (rt::kernel_level_runs_here(level)) out.push_back(level);
  return out;
}

inline std::string level_list(const std::vector<rt::KernelLevel>& levels) {
  std::string out;
  for (rt::KernelLevel level : levels) {
    if (!out.empty()) out += ", ";
    out += rt::kernel_level_name(level);
  }
  return out;
}

// Exact equality of doubles as bit patterns: stricter than ==, which calls 0.0 and -0.0 equal
// (and a NaN unequal to itself).
inline bool same_bits(double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }

inline bool identical(const rt::Candidate& a, const rt::Candidate& b) {
  return a == b && same_bits(a.x, b.x) && same_bits(a.y, b.y) && same_bits(a.cov_xx, b.cov_xx) &&
         same_bits(a.cov_xy, b.cov_xy) && same_bits(a.cov_yy, b.cov_yy) && same_bits(a.axis_angle, b.axis_angle) &&
         same_bits(a.axis_major_px2, b.axis_major_px2) && same_bits(a.axis_minor_px2, b.axis_minor_px2) &&
         same_bits(a.axis_sigma, b.axis_sigma);
}

inline std::string describe(const rt::Candidate& c) {
  char buffer[480];
  std::snprintf(buffer, sizeof buffer,
                "{x %.17g (%016llx) y %.17g (%016llx) score %d pixels %d cov %.17g %.17g %.17g clipped %d "
                "axis %.17g (%016llx) spread %.17g %.17g sigma %.17g}",
                c.x, static_cast<unsigned long long>(std::bit_cast<std::uint64_t>(c.x)), c.y,
                static_cast<unsigned long long>(std::bit_cast<std::uint64_t>(c.y)), c.score, c.pixels, c.cov_xx,
                c.cov_xy, c.cov_yy, c.clipped ? 1 : 0, c.axis_angle,
                static_cast<unsigned long long>(std::bit_cast<std::uint64_t>(c.axis_angle)), c.axis_major_px2,
                c.axis_minor_px2, c.axis_sigma);
  return buffer;
}

inline std::string describe(const rt::DetectorStats& s) {
  std::ostringstream out;
  out << "{dart_pixels " << s.dart_pixels << " filtered_pixels " << s.filtered_pixels << " regions " << s.regions
      << " truncated " << s.truncated << "}";
  return out.str();
}

inline std::string describe(const rt::DetectorConfig& c) {
  std::ostringstream out;
  out << "{hue " << c.hue_min_deg << ".." << c.hue_max_deg << " value " << c.value_min << ".." << c.value_max
      << " chroma_min " << c.chroma_min << " min_neighbours " << c.min_neighbours << " min_pixels " << c.min_pixels
      << " leaf_size " << c.leaf_size << " max_candidates " << c.max_candidates << " position "
      << (c.position == rt::CandidatePosition::blob_centroid ? "blob" : "tie") << " base_sigma " << c.base_sigma_px
      << "}";
  return out.str();
}

inline std::string describe(const BayerView& v) {
  std::ostringstream out;
  out << v.width << "x" << v.height << " at sensor (" << v.offset_x << "," << v.offset_y << ") stride " << v.stride
      << (v.data == nullptr ? " data null" : "");
  return out.str();
}

// Empty when the lists are identical element by element (doubles bit for bit).
inline std::string candidate_difference(std::span<const rt::Candidate> reference, std::span<const rt::Candidate> fast) {
  const std::size_t common = std::min(reference.size(), fast.size());
  for (std::size_t k = 0; k < common; ++k) {
    if (!identical(reference[k], fast[k]))
      return "candidate " + std::to_string(k) + ": reference " + describe(reference[k]) + " fast " + describe(fast[k]);
  }
  if (reference.size() != fast.size()) {
    std::string out = "candidate count: reference " + std::to_string(reference.size()) + " fast " +
                      std::to_string(fast.size());
    if (reference.size() > common) out += "; first missing " + describe(reference[common]);
    if (fast.size() > common) out += "; first extra " + describe(fast[common]);
    return out;
  }
  return {};
}

inline std::string stats_difference(const rt::DetectorStats& reference, const rt::DetectorStats& fast) {
  if (reference == fast) return {};
  return "stats: reference " + describe(reference) + " fast " + describe(fast);
}

// Empty when the filtered planes have the same size and the same pixels.
inline std::string plane_difference(const rt::ReferenceDetector& reference, const rt::FastDetector& fast) {
  if (reference.plane_width() != fast.plane_width() || reference.plane_height() != fast.plane_height()) {
    return "plane size: reference " + std::to_string(reference.plane_width()) + "x" +
           std::to_string(reference.plane_height()) + " fast " + std::to_string(fast.plane_width()) + "x" +
           std::to_string(fast.plane_height());
  }
  const std::span<const std::uint8_t> mask = reference.filtered_mask();
  const int w = reference.plane_width(), h = reference.plane_height();
  int differing = 0;
  std::string first;
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i) {
      const bool expected = mask[static_cast<std::size_t>(j) * static_cast<std::size_t>(w) + static_cast<std::size_t>(i)] != 0;
      if (expected == fast.filtered(i, j)) continue;
      if (differing++ == 0)
        first = "filtered plane pixel (" + std::to_string(i) + "," + std::to_string(j) + "): reference " +
                std::to_string(expected) + " fast " + std::to_string(!expected);
    }
  if (differing == 0) return {};
  return first + " (" + std::to_string(differing) + " pixels differ)";
}

// Everything a fast detector must agree on after both ran detect() on the same window.
inline std::string output_difference(const rt::ReferenceDetector& reference, std::span<const rt::Candidate> expected,
                                     const rt::FastDetector& fast, std::span<const rt::Candidate> found) {
  std::string out = candidate_difference(expected, found);
  const std::string stats = stats_difference(reference.stats(), fast.stats());
  const std::string plane = plane_difference(reference, fast);
  for (const std::string* part : {&stats, &plane}) {
    if (part->empty()) continue;
    if (!out.empty()) out += "; ";
    out += *part;
  }
  return out;
}

// One reference and one fast detector per level under test, all with the same configuration and
// construction size; check() runs every one of them on a window and compares.
class EquivalenceRig {
 public:
  EquivalenceRig(const rt::DetectorConfig& config, int max_width, int max_height)
      : config_(config), max_width_(max_width), max_height_(max_height),
        reference_(std::make_unique<rt::ReferenceDetector>(config, max_width, max_height)) {
    for (rt::KernelLevel level : levels_under_test()) fast_.emplace_back(config, max_width, max_height, level);
  }

  // `what` names the input class, `seed` the generator seed that reproduces it.
  ::testing::AssertionResult check(const BayerView& view, std::string_view what, std::uint64_t seed) {
    const std::span<const rt::Candidate> expected = reference_->detect(view);
    return compare_all(expected, view, nullptr, what, seed, [&](rt::FastDetector& f) { return f.detect(view); });
  }
  // ROI mode through FastDetector::detect(view, window).
  ::testing::AssertionResult check(const BayerView& view, const SensorWindow& window, std::string_view what,
                                   std::uint64_t seed) {
    const std::span<const rt::Candidate> expected = reference_->detect(view, window);
    return compare_all(expected, view, &window, what, seed,
                       [&](rt::FastDetector& f) { return f.detect(view, window); });
  }

  // After this many failed checks a test should stop: the first few diagnoses say it all.
  bool gave_up() const { return failures_ >= 3; }
  long checks() const { return checks_; }
  const rt::ReferenceDetector& reference() const { return *reference_; }
  std::vector<rt::FastDetector>& fast() { return fast_; }

 private:
  template <class Detect>
  ::testing::AssertionResult compare_all(std::span<const rt::Candidate> expected, const BayerView& view,
                                         const SensorWindow* window, std::string_view what, std::uint64_t seed,
                                         Detect&& detect) {
    ++checks_;
    for (rt::FastDetector& fast : fast_) {
      const std::span<const rt::Candidate> found = detect(fast);
      const std::string difference = output_difference(*reference_, expected, fast, found);
      if (difference.empty()) continue;
      ++failures_;
      std::ostringstream out;
      out << "level " << rt::kernel_level_name(fast.level()) << ", input " << what << ", seed " << seed << ", view "
          << describe(view);
      if (window != nullptr)
        out << ", window " << window->width << "x" << window->height << " at (" << window->x << "," << window->y << ")";
      out << ", detector " << max_width_ << "x" << max_height_ << ", config " << describe(config_) << ": " << difference
          << "; reference stats " << describe(reference_->stats());
      return ::testing::AssertionFailure() << out.str();
    }
    return ::testing::AssertionSuccess();
  }

  rt::DetectorConfig config_;
  int max_width_, max_height_;
  std::unique_ptr<rt::ReferenceDetector> reference_;
  std::vector<rt::FastDetector> fast_;
  long checks_ = 0;
  int failures_ = 0;
};

// Asserts that the rig really forces each level (a level that cannot run would silently be
// replaced by the best one) and prints which levels a test covers.
inline void expect_every_level_forced(EquivalenceRig& rig, std::string_view test_name) {
  const std::vector<rt::KernelLevel> levels = levels_under_test();
  ASSERT_EQ(rig.fast().size(), levels.size());
  for (std::size_t k = 0; k < levels.size(); ++k) EXPECT_EQ(rig.fast()[k].level(), levels[k]);
  std::printf("[%.*s] levels tested: %s\n", static_cast<int>(test_name.size()), test_name.data(),
              level_list(levels).c_str());
}

}  // namespace dartcatch::test
