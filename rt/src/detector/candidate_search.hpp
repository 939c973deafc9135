#pragma once
// Steps 6-9 of docs/detector.md (recursive split, grouping, position, order) over any filtered
// plane: the reference detector's byte mask with a full integral image and the fast detector's
// bit rows with a sparse one run exactly this code, so their candidates agree by construction
// once their planes do (and the property tests check the planes).
//
// A Plane provides:
//   int width() const; int height() const;
//   int count(const PlaneRect&) const;              // filtered pixels in the half-open rectangle
//   template <class F> void for_each_filtered(int j, int x0, int x1, F&& f) const;
//                                                  // f(i) for each filtered i in [x0,x1) of row j
#include <algorithm>
#include <cstdint>
#include <span>
#include <vector>

#include "dartcatch/drivers/bayer_image.hpp"
#include "dartcatch/rt/detector/candidate.hpp"
#include "dartcatch/rt/detector/detector_config.hpp"
#include "dartcatch/rt/detector/detector_stats.hpp"

namespace dartcatch::rt::detail {

// Step 1 of docs/detector.md, the same for every detector: the colour plane of a window is
// (width - 1) x (height - 1); none for a window larger than the construction size (which sets
// stats.truncated) or one too small or without data.
struct PlaneSize {
  int width = 0, height = 0;
  bool empty() const { return width == 0; }
};

inline PlaneSize plane_of(const BayerView& image, int max_width, int max_height, DetectorStats& stats) {
  if (image.width > max_width || image.height > max_height) {
    stats.truncated = true;
    return {};
  }
  if (image.width < 2 || image.height < 2 || image.data == nullptr) return {};
  return {image.width - 1, image.height - 1};
}

// Half-open plane rectangle [x0,x1) x [y0,y1).
struct PlaneRect {
  int x0, y0, x1, y1;
};

// Sums of pixel positions a centroid and its variance are made of (exact, int64).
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

class CandidateSearch {
 public:
  // Fixed capacities (docs/detector.md): leaves of the split (and so groups), and the explicit
  // split stack (its depth is about 2 log2(side); 256 is never reached by a real sensor).
  static constexpr int kMaxLeaves = 1024;
  static constexpr int kMaxStack = 256;

  explicit CandidateSearch(const DetectorConfig& config);

  // Candidates of the plane, best first, in sensor coordinates; valid until the next run().
  // Adds regions and truncation to `stats`.
  template <class Plane>
  std::span<const Candidate> run(const Plane& plane, int offset_x, int offset_y, DetectorStats& stats);

  void clear() { candidate_count_ = 0; }

 private:
  // A group's candidate before ordering; the mean position and the region drive suppression.
  struct Scored {
    Candidate candidate;
    double mean_i, mean_j;
    PlaneRect region;
  };

  template <class Plane>
  void split_into_leaves(const Plane& plane, DetectorStats& stats);
  template <class Plane>
  bool score_region(const Plane& plane, const PlaneRect& region, int offset_x, int offset_y,
                    Scored& out) const;
  int group_leaves();
  void order_candidates(int scored_count, DetectorStats& stats);
  void fill_candidate(const Moments& m, int best, int pixels, const PlaneRect& region, int plane_w,
                      int plane_h, int offset_x, int offset_y, Scored& out) const;
  // The principal axis of the blob's pixels (Candidate::axis_*).
  static void fill_orientation(const Moments& blob, Candidate& c);

  DetectorConfig config_;
  int leaf_size_;  // config values made safe once (docs/detector.md, "Defaults")
  int min_pixels_;
  int max_candidates_;
  std::vector<PlaneRect> stack_;
  std::vector<PlaneRect> leaves_;
  int leaf_count_ = 0;
  std::vector<int> group_;             // union-find parent per leaf
  std::vector<PlaneRect> group_box_;   // bounding box per group
  std::vector<Scored> scored_;         // one per group, sorted in place
  std::vector<Candidate> candidates_;
  std::size_t candidate_count_ = 0;
};

template <class Plane>
std::span<const Candidate> CandidateSearch::run(const Plane& plane, int offset_x, int offset_y,
                                                DetectorStats& stats) {
  candidate_count_ = 0;
  leaf_count_ = 0;
  split_into_leaves(plane, stats);
  stats.regions = leaf_count_;
  const int groups = group_leaves();
  int scored = 0;
  for (int g = 0; g < groups; ++g) {
    if (score_region(plane, group_box_[g], offset_x, offset_y, scored_[scored])) ++scored;
  }
  order_candidates(scored, stats);
  return {candidates_.data(), candidate_count_};
}

template <class Plane>
void CandidateSearch::split_into_leaves(const Plane& plane, DetectorStats& stats) {
  // The bounding box of the filtered pixels of r (r holds at least one). Leaves are cut from
  // the plane without regard to the blobs, so a raw leaf can carry up to leaf_size - 1 empty
  // columns; grouping raw leaves would merge blobs ~2*leaf_size apart and put the tie centroid
  // between them.
  auto tight_box = [&plane](PlaneRect t) {
    while (plane.count(PlaneRect{t.x0, t.y0, t.x0 + 1, t.y1}) == 0) ++t.x0;
    while (plane.count(PlaneRect{t.x1 - 1, t.y0, t.x1, t.y1}) == 0) --t.x1;
    while (plane.count(PlaneRect{t.x0, t.y0, t.x1, t.y0 + 1}) == 0) ++t.y0;
    while (plane.count(PlaneRect{t.x0, t.y1 - 1, t.x1, t.y1}) == 0) --t.y1;
    return t;
  };
  int top = 0;
  stack_[top++] = PlaneRect{0, 0, plane.width(), plane.height()};
  const int quarter = leaf_size_ / 4;
  while (top > 0) {
    const PlaneRect r = stack_[--top];
    if (plane.count(r) < min_pixels_) continue;
    const int w = r.x1 - r.x0;
    const int h = r.y1 - r.y0;
    if (w <= leaf_size_ && h <= leaf_size_) {
      if (leaf_count_ < kMaxLeaves) {
        leaves_[leaf_count_++] = tight_box(r);
      } else {
        stats.truncated = true;
      }
      continue;
    }
    // Halves overlapping by 2*quarter around the middle: a blob no wider than leaf_size/2 lies
    // whole in one child (leaf_size/2 on each side, as first drafted, made children of sides up
    // to 2*leaf_size nearly as big as their parent, so the leaves multiplied exponentially).
    PlaneRect a = r;
    PlaneRect b = r;
    if (w >= h) {
      const int mid = r.x0 + w / 2;
      a.x1 = std::min(r.x1, mid + quarter);
      b.x0 = std::max(r.x0, mid - quarter);
    } else {
      const int mid = r.y0 + h / 2;
      a.y1 = std::min(r.y1, mid + quarter);
      b.y0 = std::max(r.y0, mid - quarter);
    }
    if (top + 2 > kMaxStack) {
      stats.truncated = true;  // unreachable for any real sensor: depth is ~2*log2(side)
      continue;
    }
    stack_[top++] = b;
    stack_[top++] = a;  // popped first: A is examined before B
  }
}

template <class Plane>
bool CandidateSearch::score_region(const Plane& plane, const PlaneRect& region, int offset_x,
                                   int offset_y, Scored& out) const {
  const int pw = plane.width(), ph = plane.height();
  int best = 0;
  Moments m;
  for (int j = region.y0; j < region.y1; ++j) {
    const int y0 = std::max(j - 2, 0), y1 = std::min(j + 3, ph);
    for (int i = region.x0; i < region.x1; ++i) {
      const int s = plane.count(PlaneRect{std::max(i - 2, 0), y0, std::min(i + 3, pw), y1});
      if (s < best) continue;
      if (s > best) {
        best = s;
        m = Moments{};
      }
      m.add(i, j);
    }
  }
  if (best == 0) return false;
  // Every filtered pixel of the region (there is at least one: best > 0): the blob's shape
  // (orientation) and, by default, its position.
  Moments blob;
  for (int j = region.y0; j < region.y1; ++j) {
    plane.for_each_filtered(j, region.x0, region.x1, [&blob, j](int i) { blob.add(i, j); });
  }
  if (config_.position == CandidatePosition::blob_centroid) m = blob;
  fill_candidate(m, best, plane.count(region), region, pw, ph, offset_x, offset_y, out);
  fill_orientation(blob, out.candidate);
  return true;
}

}  // namespace dartcatch::rt::detail
