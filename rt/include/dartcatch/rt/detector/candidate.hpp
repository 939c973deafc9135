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
  // Orientation of the region's filtered pixels (docs/detector.md, "Orientation"): the principal
  // axis of their spread, in sensor px (x right, y down). axis_angle is the major axis' angle from
  // +x toward +y in (-pi/2, pi/2]; axis_major_px2 >= axis_minor_px2 are the spread's eigenvalues
  // (px², the pixels' own spread, not the centroid's variance); axis_sigma (rad) is the angle's
  // standard error if the pixels were independent samples of the blob's shape,
  // sqrt(major·minor / n) / (major - minor), capped at pi/sqrt(12) (a uniformly unknown angle)
  // for round blobs. Computed in the shared candidate search from exact integer moments, so every
  // kernel gives the same bits.
  double axis_angle = 0.0;
  double axis_major_px2 = 0.0;
  double axis_minor_px2 = 0.0;
  double axis_sigma = 0.0;

  friend bool operator==(const Candidate&, const Candidate&) = default;
};

}  // namespace dartcatch::rt
