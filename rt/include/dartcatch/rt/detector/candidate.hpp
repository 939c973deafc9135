#pragma once
#include <cstdint>

namespace dartcatch::rt {

// One dart candidate in sensor pixel coordinates (ROI offset already added).
struct Candidate {
  double x = 0.0;
  double y = 0.0;
  int score = 0;        // filtered dart pixels in the best 5x5 box (0..25)
  int pixels = 0;       // filtered dart pixels in the candidate's region
  double cov_xx = 0.0;  // position covariance, px²
  double cov_xy = 0.0;
  double cov_yy = 0.0;
  // The region reaches the edge of the processed window (the 3x3 filter keeps nothing on the
  // outermost plane row/column, so "reaches" means within one pixel of it): the blob may be
  // cut by the window, and its centre is then biased toward the inside.
  bool clipped = false;

  friend bool operator==(const Candidate&, const Candidate&) = default;
};

}  // namespace dartcatch::rt
