#include "dartcatch/rt/stereo_tracker.hpp"

#include <utility>

#include "dartcatch/rt/estimator/triangulation.hpp"

namespace dartcatch::rt {

StereoTracker::StereoTracker(std::vector<CameraModel> cameras, const StereoConfig& config)
    : cameras_(std::move(cameras)), config_(config), manager_(config.tracker) {}

namespace {
Eigen::Matrix2d pixel_covariance(const Candidate& c) {
  Eigen::Matrix2d m;
  m << c.cov_xx, c.cov_xy, c.cov_xy, c.cov_yy;
  return m;
}
}  // namespace

std::span<const TrackPrediction> StereoTracker::process(std::int64_t step_ns,
                                                       std::span<const CameraDetections> per_camera) {
  ++stats_.steps;
  measurement_count_ = 0;
  if (per_camera.size() < 2 || cameras_.size() < 2 || !per_camera[0].usable || !per_camera[1].usable) {
    ++stats_.steps_without_pair;
    return manager_.process(step_ns, {});
  }
  const CameraDetections& a = per_camera[0];
  const CameraDetections& b = per_camera[1];
  // Both exposures are nearly simultaneous (one trigger); the measurement is true at their mean.
  const std::int64_t t_ns = a.mid_exposure_ns + (b.mid_exposure_ns - a.mid_exposure_ns) / 2;
  for (const Candidate& c : a.candidates) stats_.candidates_clipped += c.clipped ? 1 : 0;
  for (const Candidate& c : b.candidates) stats_.candidates_clipped += c.clipped ? 1 : 0;
  for (const Candidate& ca : a.candidates) {
    if (ca.clipped) continue;
    for (const Candidate& cb : b.candidates) {
      if (cb.clipped) continue;
      ++stats_.pairs_tried;
      const auto tri = triangulate(cameras_[0], {ca.x, ca.y}, pixel_covariance(ca), cameras_[1],
                                   {cb.x, cb.y}, pixel_covariance(cb));
      if (!tri || tri->gap > config_.max_gap_m) {
        ++stats_.pairs_rejected_gap;
        continue;
      }
      const Eigen::Vector3d& p = tri->point;
      if ((p.array() < config_.volume_min.array()).any() || (p.array() > config_.volume_max.array()).any()) {
        ++stats_.pairs_rejected_volume;
        continue;
      }
      if (measurement_count_ == measurements_.size()) continue;  // counted by the manager's cap
      measurements_[measurement_count_++] = {p, tri->covariance, t_ns};
    }
  }
  stats_.measurements += measurement_count_;
  return manager_.process(step_ns, {measurements_.data(), measurement_count_});
}

}  // namespace dartcatch::rt
