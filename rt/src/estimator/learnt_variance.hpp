#pragma once
// What the per-camera models learn per trajectory: a variance from samples (the floor by
// covariance matching on a view's innovation, the centre-of-mass model's wobble), as an
// exponential average within bounds.
#include <Eigen/Core>
#include <algorithm>

namespace dartcatch::rt {

// Covariance matching: for an innovation r of two plane constraints h whose covariance without
// the floor is `expected`, E[r rᵀ] = expected + floor² h hᵀ, so this is an unbiased sample of
// floor² (negative samples included, so no bias).
inline double floor_sample(const Eigen::Vector2d& r, const Eigen::Matrix2d& expected,
                           const Eigen::Matrix<double, 2, 3>& h) {
  return (r.squaredNorm() - expected.trace()) / (h * h.transpose()).trace();
}

// The exponential average of a variance with `gain` per sample, kept within
// [lo_sigma², hi_sigma²].
inline double learnt_variance(double variance, double sample, double gain, double lo_sigma, double hi_sigma) {
  return std::clamp((1.0 - gain) * variance + gain * sample, lo_sigma * lo_sigma, hi_sigma * hi_sigma);
}

}  // namespace dartcatch::rt
