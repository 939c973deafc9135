// Per-group position from the best 5x5 box with the tie centroid (docs/detector.md, step 8) and
// the final ordering with suppression (step 9).
#include <algorithm>
#include <cstdint>

#include "dartcatch/rt/detector/reference_detector.hpp"

namespace dartcatch::rt {

namespace {

// n*sum(a*b) - sum(a)*sum(b) can exceed int64 for large planes with many ties (a solid dart-blue
// frame); 128 bits keep it exact for any sensor, and the conversion to double rounds to nearest.
__extension__ using Wide = __int128;

// Variance of the tie centroid: the ties' spread divided by their number (docs/detector.md).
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

namespace {
// Sums of the pixel positions a centroid and its variance are made of (exact, int64).
struct Moments {
  std::int64_t n = 0, si = 0, sj = 0, sii = 0, sjj = 0, sij = 0;
  void add(int i, int j) {
    ++n;
    si += i;
    sj += j;
    sii += static_cast<std::int64_t>(i) * i;
    sjj += static_cast<std::int64_t>(j) * j;
    sij += static_cast<std::int64_t>(i) * j;
  }
};
}  // namespace

bool ReferenceDetector::score_region(const Rect& region, int offset_x, int offset_y,
                                     Scored& out) const {
  int best = 0;
  Moments m;
  for (int j = region.y0; j < region.y1; ++j) {
    const int y0 = std::max(j - 2, 0), y1 = std::min(j + 3, plane_h_);
    for (int i = region.x0; i < region.x1; ++i) {
      const int s = count(Rect{std::max(i - 2, 0), y0, std::min(i + 3, plane_w_), y1});
      if (s < best) continue;
      if (s > best) {
        best = s;
        m = Moments{};
      }
      m.add(i, j);
    }
  }
  if (best == 0) return false;

  if (config_.position == CandidatePosition::blob_centroid) {
    // Centroid of every filtered pixel of the region (there is at least one: best > 0).
    m = Moments{};
    for (int j = region.y0; j < region.y1; ++j) {
      const std::uint8_t* row = filtered_.data() + static_cast<std::ptrdiff_t>(j) * plane_w_;
      for (int i = region.x0; i < region.x1; ++i) {
        if (row[i] != 0) m.add(i, j);
      }
    }
  }

  const double base = config_.base_sigma_px * config_.base_sigma_px;
  out.mean_i = static_cast<double>(m.si) / static_cast<double>(m.n);
  out.mean_j = static_cast<double>(m.sj) / static_cast<double>(m.n);
  out.region = region;
  Candidate& c = out.candidate;
  // Plane pixel (i,j) is centred at window (i+0.5, j+0.5); the offset moves it onto the sensor.
  c.x = out.mean_i + 0.5 + static_cast<double>(offset_x);
  c.y = out.mean_j + 0.5 + static_cast<double>(offset_y);
  c.score = best;
  c.pixels = count(region);
  c.cov_xx = centroid_variance(m.n, m.sii, m.si, m.si) + base;
  c.cov_xy = centroid_variance(m.n, m.sij, m.si, m.sj);
  c.cov_yy = centroid_variance(m.n, m.sjj, m.sj, m.sj) + base;
  c.clipped = region.x0 <= 1 || region.y0 <= 1 || region.x1 >= plane_w_ - 1 || region.y1 >= plane_h_ - 1;
  return true;
}

void ReferenceDetector::order_candidates(int scored_count) {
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
      const Rect& r = scored_[e].region;
      inside_earlier = c.mean_i >= r.x0 && c.mean_i <= r.x1 - 1 && c.mean_j >= r.y0 &&
                       c.mean_j <= r.y1 - 1;
    }
    if (inside_earlier) continue;
    if (kept == max_candidates_) {
      stats_.truncated = true;
      break;
    }
    scored_[kept] = c;
    candidates_[static_cast<std::size_t>(kept)] = c.candidate;
    ++kept;
  }
  candidate_count_ = static_cast<std::size_t>(kept);
}

}  // namespace dartcatch::rt
