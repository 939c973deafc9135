// The paper's recursive binary split over the integral image (docs/detector.md, step 6) and the
// grouping of touching leaves (step 7). Explicit stack and fixed capacities: no recursion, no
// allocation.
#include <algorithm>

#include "dartcatch/rt/detector/reference_detector.hpp"

namespace dartcatch::rt {

ReferenceDetector::Rect ReferenceDetector::tight_box(const Rect& r) const {
  // The bounding box of the filtered pixels in r (r holds at least one). Leaves are cut from
  // the plane without regard to the blobs, so a raw leaf can carry up to leaf_size - 1 empty
  // columns; grouping raw leaves would merge blobs ~2*leaf_size apart and put the tie centroid
  // between them.
  Rect t = r;
  while (count(Rect{t.x0, t.y0, t.x0 + 1, t.y1}) == 0) ++t.x0;
  while (count(Rect{t.x1 - 1, t.y0, t.x1, t.y1}) == 0) --t.x1;
  while (count(Rect{t.x0, t.y0, t.x1, t.y0 + 1}) == 0) ++t.y0;
  while (count(Rect{t.x0, t.y1 - 1, t.x1, t.y1}) == 0) --t.y1;
  return t;
}

void ReferenceDetector::split_into_leaves() {
  int top = 0;
  stack_[top++] = Rect{0, 0, plane_w_, plane_h_};
  const int quarter = leaf_size_ / 4;
  while (top > 0) {
    const Rect r = stack_[--top];
    if (count(r) < min_pixels_) continue;
    const int w = r.x1 - r.x0;
    const int h = r.y1 - r.y0;
    if (w <= leaf_size_ && h <= leaf_size_) {
      if (leaf_count_ < kMaxLeaves) {
        leaves_[leaf_count_++] = tight_box(r);
      } else {
        stats_.truncated = true;
      }
      continue;
    }
    // Halves overlapping by 2*quarter around the middle: a blob no wider than leaf_size/2 lies
    // whole in one child (leaf_size/2 on each side, as first drafted, made children of sides up
    // to 2*leaf_size nearly as big as their parent, so the leaves multiplied exponentially).
    Rect a = r;
    Rect b = r;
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
      stats_.truncated = true;  // unreachable for any real sensor: depth is ~2*log2(side)
      continue;
    }
    stack_[top++] = b;
    stack_[top++] = a;  // popped first: A is examined before B
  }
}

namespace {

// Rectangles overlap or touch, diagonally included: a grown by one on every side meets b.
bool touches(int ax0, int ay0, int ax1, int ay1, int bx0, int by0, int bx1, int by1) {
  return ax0 <= bx1 && bx0 <= ax1 && ay0 <= by1 && by0 <= ay1;
}

int find_root(std::vector<int>& parent, int k) {
  while (parent[k] != k) {
    parent[k] = parent[parent[k]];  // path halving
    k = parent[k];
  }
  return k;
}

}  // namespace

int ReferenceDetector::group_leaves() {
  for (int k = 0; k < leaf_count_; ++k) group_[k] = k;
  for (int a = 0; a < leaf_count_; ++a) {
    const Rect& ra = leaves_[a];
    for (int b = a + 1; b < leaf_count_; ++b) {
      const Rect& rb = leaves_[b];
      if (!touches(ra.x0, ra.y0, ra.x1, ra.y1, rb.x0, rb.y0, rb.x1, rb.y1)) continue;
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
    const Rect& leaf = leaves_[k];
    if (group_[k] == k) {
      group_box_[groups] = leaf;
      group_[k] = -1 - groups;
      ++groups;
      continue;
    }
    Rect& box = group_box_[-1 - group_[group_[k]]];
    box.x0 = std::min(box.x0, leaf.x0);
    box.y0 = std::min(box.y0, leaf.y0);
    box.x1 = std::max(box.x1, leaf.x1);
    box.y1 = std::max(box.y1, leaf.y1);
  }
  return groups;
}

}  // namespace dartcatch::rt
