// The plane-independent parts of the candidate search: grouping of touching leaves (step 7),
// the candidate's numbers (step 8) and the final order with suppression (step 9).
#include "detector/candidate_search.hpp"

#include <cmath>

namespace dartcatch::rt::detail {

CandidateSearch::CandidateSearch(const DetectorConfig& config)
    : config_(config),
      // A leaf side below 1 or a pixel floor below 1 would make the search degenerate (no
      // leaves, or every empty rectangle a leaf); clamping keeps detect() total.
      leaf_size_(std::max(config.leaf_size, 1)),
      min_pixels_(std::max(config.min_pixels, 1)),
      max_candidates_(std::clamp(config.max_candidates, 0, kMaxLeaves)),
      stack_(kMaxStack),
      leaves_(kMaxLeaves),
      group_(kMaxLeaves, 0),
      group_box_(kMaxLeaves),
      scored_(kMaxLeaves),
      candidates_(static_cast<std::size_t>(max_candidates_)) {}

namespace {

// Rectangles overlap or touch, diagonally included: a grown by one on every side meets b.
bool touches(const PlaneRect& a, const PlaneRect& b) {
  return a.x0 <= b.x1 && b.x0 <= a.x1 && a.y0 <= b.y1 && b.y0 <= a.y1;
}

int find_root(std::vector<int>& parent, int k) {
  while (parent[k] != k) {
    parent[k] = parent[parent[k]];  // path halving
    k = parent[k];
  }
  return k;
}

// n*sum(a*b) - sum(a)*sum(b) can exceed int64 for large planes with many ties (a solid dart-blue
// frame); 128 bits keep it exact for any sensor, and the conversion to double rounds to nearest.
__extension__ using Wide = __int128;

// Variance of the centroid: the pixels' spread divided by their number (docs/detector.md).
double centroid_variance(std::int64_t n, std::int64_t sum_ab, std::int64_t sum_a, std::int64_t sum_b) {
  const Wide numerator = static_cast<Wide>(n) * sum_ab - static_cast<Wide>(sum_a) * sum_b;
  const double nd = static_cast<double>(n);
  return static_cast<double>(numerator) / (nd * nd * nd);
}

// Score desc, pixels desc, y asc, x asc.
bool ranks_before(const Candidate& a, const Candidate& b) {
  if (a.score != b.score) return a.score > b.score;
  if (a.pixels != b.pixels) return a.pixels > b.pixels;
  if (a.y != b.y) return a.y < b.y;
  return a.x < b.x;
}

}  // namespace

int CandidateSearch::group_leaves() {
  for (int k = 0; k < leaf_count_; ++k) group_[k] = k;
  for (int a = 0; a < leaf_count_; ++a) {
    for (int b = a + 1; b < leaf_count_; ++b) {
      if (!touches(leaves_[a], leaves_[b])) continue;
      const int root_a = find_root(group_, a);
      const int root_b = find_root(group_, b);
      // The smaller index becomes the root, so a group's root is its first leaf.
      if (root_a != root_b) group_[std::max(root_a, root_b)] = std::min(root_a, root_b);
    }
  }
  // Flatten: every leaf points straight at its root, which is its group's first (smallest) leaf.
  for (int k = 0; k < leaf_count_; ++k) group_[k] = find_root(group_, k);
  // Number the groups in order of their first leaf. A root's slot is overwritten with its group
  // number, stored as -1 - g; later leaves still hold their root's index and read it from there.
  int groups = 0;
  for (int k = 0; k < leaf_count_; ++k) {
    const PlaneRect& leaf = leaves_[k];
    if (group_[k] == k) {
      group_box_[groups] = leaf;
      group_[k] = -1 - groups;
      ++groups;
      continue;
    }
    PlaneRect& box = group_box_[-1 - group_[group_[k]]];
    box.x0 = std::min(box.x0, leaf.x0);
    box.y0 = std::min(box.y0, leaf.y0);
    box.x1 = std::max(box.x1, leaf.x1);
    box.y1 = std::max(box.y1, leaf.y1);
  }
  return groups;
}

void CandidateSearch::fill_candidate(const Moments& m, int best, int pixels, const PlaneRect& region,
                                     int plane_w, int plane_h, int offset_x, int offset_y,
                                     Scored& out) const {
  const double base = config_.base_sigma_px * config_.base_sigma_px;
  out.mean_i = static_cast<double>(m.si) / static_cast<double>(m.n);
  out.mean_j = static_cast<double>(m.sj) / static_cast<double>(m.n);
  out.region = region;
  Candidate& c = out.candidate;
  // Plane pixel (i,j) is centred at window (i+0.5, j+0.5); the offset moves it onto the sensor.
  c.x = out.mean_i + 0.5 + static_cast<double>(offset_x);
  c.y = out.mean_j + 0.5 + static_cast<double>(offset_y);
  c.score = best;
  c.pixels = pixels;
  c.cov_xx = centroid_variance(m.n, m.sii, m.si, m.si) + base;
  c.cov_xy = centroid_variance(m.n, m.sij, m.si, m.sj);
  c.cov_yy = centroid_variance(m.n, m.sjj, m.sj, m.sj) + base;
  c.clipped = region.x0 <= 1 || region.y0 <= 1 || region.x1 >= plane_w - 1 || region.y1 >= plane_h - 1;
}

void CandidateSearch::fill_orientation(const Moments& blob, Candidate& c) {
  const double n = static_cast<double>(blob.n);
  // The pixels' spread is n times the centroid's variance.
  const double sxx = centroid_variance(blob.n, blob.sii, blob.si, blob.si) * n;
  const double sxy = centroid_variance(blob.n, blob.sij, blob.si, blob.sj) * n;
  const double syy = centroid_variance(blob.n, blob.sjj, blob.sj, blob.sj) * n;
  const double half_diff = 0.5 * (sxx - syy);
  const double radius = std::sqrt(half_diff * half_diff + sxy * sxy);
  const double mean = 0.5 * (sxx + syy);
  c.axis_major_px2 = mean + radius;
  c.axis_minor_px2 = std::max(0.0, mean - radius);
  c.axis_angle = 0.5 * std::atan2(2.0 * sxy, sxx - syy);
  // Sampling error of the angle: in the principal frame the angle is spread_xy / (major - minor)
  // and var(spread_xy) = E[x² y²] / n = major·minor / n for independent coordinates. Each pixel
  // is a unit square (its own spread 1/12 px² per axis), so a one-pixel-wide line is not exact.
  constexpr double kUnknownAngleSigma = 0.9068996821171089;  // pi / sqrt(12)
  constexpr double kPixelSpread = 1.0 / 12.0;
  const double separation = 2.0 * radius;
  const double sigma =
      separation > 0.0
          ? std::sqrt((c.axis_major_px2 + kPixelSpread) * (c.axis_minor_px2 + kPixelSpread) / n) / separation
          : kUnknownAngleSigma;
  c.axis_sigma = std::min(sigma, kUnknownAngleSigma);
}

void CandidateSearch::order_candidates(int scored_count, DetectorStats& stats) {
  // Insertion sort: stable, allocation-free (std::stable_sort may allocate) and fast for the
  // handful of groups a frame has.
  for (int k = 1; k < scored_count; ++k) {
    const Scored moving = scored_[k];
    int at = k;
    while (at > 0 && ranks_before(moving.candidate, scored_[at - 1].candidate)) {
      scored_[at] = scored_[at - 1];
      --at;
    }
    scored_[at] = moving;
  }
  // Kept candidates are compacted to the front of scored_, where later ones test against them.
  int kept = 0;
  for (int k = 0; k < scored_count; ++k) {
    const Scored& c = scored_[k];
    bool inside_earlier = false;
    for (int e = 0; e < kept && !inside_earlier; ++e) {
      const PlaneRect& r = scored_[e].region;
      inside_earlier = c.mean_i >= r.x0 && c.mean_i <= r.x1 - 1 && c.mean_j >= r.y0 &&
                       c.mean_j <= r.y1 - 1;
    }
    if (inside_earlier) continue;
    if (kept == max_candidates_) {
      stats.truncated = true;
      break;
    }
    scored_[kept] = c;
    candidates_[static_cast<std::size_t>(kept)] = c.candidate;
    ++kept;
  }
  candidate_count_ = static_cast<std::size_t>(kept);
}

}  // namespace dartcatch::rt::detail
