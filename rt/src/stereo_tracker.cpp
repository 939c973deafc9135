#include "dartcatch/rt/stereo_tracker.hpp"

#include <algorithm>
#include <utility>

#include "dartcatch/rt/estimator/triangulation.hpp"

namespace dartcatch::rt {

std::optional<MeasurementModel> parse_measurement_model(std::string_view name) {
  if (name == "viewline-midpoint") return MeasurementModel::viewline_midpoint;
  if (name == "per-camera") return MeasurementModel::per_camera;
  if (name == "per-camera-com") return MeasurementModel::per_camera_com;
  if (name == "per-camera-swing") return MeasurementModel::per_camera_swing;
  return std::nullopt;
}

std::string_view measurement_model_name(MeasurementModel model) {
  switch (model) {
    case MeasurementModel::per_camera: return "per-camera";
    case MeasurementModel::per_camera_com: return "per-camera-com";
    case MeasurementModel::per_camera_swing: return "per-camera-swing";
    case MeasurementModel::viewline_midpoint: break;
  }
  return "viewline-midpoint";
}

namespace {
TrackerConfig tracker_config_for(const StereoConfig& config) {
  TrackerConfig t = config.tracker;
  t.track_centre_of_mass = config.model == MeasurementModel::per_camera_com;
  t.track_swing = config.model == MeasurementModel::per_camera_swing;
  return t;
}
}  // namespace

StereoTracker::StereoTracker(std::vector<CameraModel> cameras, const StereoConfig& config)
    : cameras_(std::move(cameras)), config_(config), manager_(tracker_config_for(config)) {}

namespace {
// Per-camera model: at most this many cameras, and this many candidates per camera of cameras 0
// and 1 can seed a trajectory (the detector's max_candidates is at most 16).
constexpr std::size_t kMaxCameras = 16;
constexpr std::size_t kMaxSeedCandidates = 16;

Eigen::Matrix2d pixel_covariance(const Candidate& c) {
  Eigen::Matrix2d m;
  m << c.cov_xx, c.cov_xy, c.cov_xy, c.cov_yy;
  return m;
}

// Every unclipped candidate pair of cameras 0 and 1 whose viewlines meet inside the working
// volume: on_point(index in a, index in b, point, covariance).
template <typename OnPoint>
void for_each_pair(const std::vector<CameraModel>& cameras, const StereoConfig& config, const CameraDetections& a,
                   const CameraDetections& b, StereoStats& stats, OnPoint&& on_point) {
  for (std::size_t ia = 0; ia < a.candidates.size(); ++ia) {
    const Candidate& ca = a.candidates[ia];
    if (ca.clipped) continue;
    for (std::size_t ib = 0; ib < b.candidates.size(); ++ib) {
      const Candidate& cb = b.candidates[ib];
      if (cb.clipped) continue;
      ++stats.pairs_tried;
      const auto tri = triangulate(cameras[0], {ca.x, ca.y}, pixel_covariance(ca), cameras[1], {cb.x, cb.y},
                                   pixel_covariance(cb));
      if (!tri || tri->gap > config.max_gap_m) {
        ++stats.pairs_rejected_gap;
        continue;
      }
      const Eigen::Vector3d& p = tri->point;
      if ((p.array() < config.volume_min.array()).any() || (p.array() > config.volume_max.array()).any()) {
        ++stats.pairs_rejected_volume;
        continue;
      }
      on_point(ia, ib, p, tri->covariance);
    }
  }
}
}  // namespace

std::span<const TrackPrediction> StereoTracker::process(std::int64_t step_ns,
                                                       std::span<const CameraDetections> per_camera) {
  ++stats_.steps;
  measurement_count_ = 0;
  if (config_.model != MeasurementModel::viewline_midpoint) return process_per_camera(step_ns, per_camera);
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
  for_each_pair(cameras_, config_, a, b, stats_,
                [&](std::size_t, std::size_t, const Eigen::Vector3d& p, const Eigen::Matrix3d& cov) {
                  if (measurement_count_ == measurements_.size()) return;  // counted by the manager's cap
                  measurements_[measurement_count_++] = {p, cov, t_ns};
                });
  stats_.measurements += measurement_count_;
  return manager_.process(step_ns, {measurements_.data(), measurement_count_});
}

std::span<const TrackPrediction> StereoTracker::process_per_camera(std::int64_t step_ns,
                                                                  std::span<const CameraDetections> per_camera) {
  const std::size_t cameras = std::min({per_camera.size(), cameras_.size(), kMaxCameras});
  // The usable cameras in exposure order (insertion sort; ties keep camera order), so the
  // filter moves forward in time through the step.
  std::array<std::size_t, kMaxCameras> order{};
  std::size_t usable = 0;
  for (std::size_t c = 0; c < cameras; ++c) {
    if (!per_camera[c].usable) continue;
    std::size_t at = usable++;
    while (at > 0 && per_camera[order[at - 1]].mid_exposure_ns > per_camera[c].mid_exposure_ns) {
      order[at] = order[at - 1];
      --at;
    }
    order[at] = c;
  }

  std::array<std::array<int, kMaxSeedCandidates>, 2> view_of{};
  for (auto& row : view_of) row.fill(-1);
  std::size_t n_views = 0;
  for (std::size_t o = 0; o < usable; ++o) {
    const std::size_t c = order[o];
    const CameraDetections& d = per_camera[c];
    for (std::size_t k = 0; k < d.candidates.size(); ++k) {
      const Candidate& cand = d.candidates[k];
      if (cand.clipped) {
        ++stats_.candidates_clipped;
        continue;
      }
      if (n_views == views_.size()) {
        ++stats_.views_over_capacity;
        continue;
      }
      auto view = make_view_measurement(cameras_[c], static_cast<int>(c), {cand.x, cand.y},
                                              pixel_covariance(cand), d.mid_exposure_ns);
      if (!view) {
        ++stats_.views_rejected;
        continue;
      }
      if (config_.model == MeasurementModel::per_camera_com) {
        const double sigma = std::max(cand.axis_sigma, config_.tracker.image_axis_sigma_min_rad);
        if (const auto axis = make_axis_view(cameras_[c], static_cast<int>(c), {cand.x, cand.y}, cand.axis_angle,
                                             sigma)) {
          view->axis = *axis;
          view->has_axis = true;
        }
      }
      if (c < 2 && k < kMaxSeedCandidates) view_of[c][k] = static_cast<int>(n_views);
      views_[n_views++] = *view;
    }
  }
  stats_.view_measurements += n_views;

  std::size_t n_seeds = 0;
  if (cameras >= 2 && per_camera[0].usable && per_camera[1].usable) {
    const CameraDetections& a = per_camera[0];
    const CameraDetections& b = per_camera[1];
    const std::int64_t t_ns = a.mid_exposure_ns + (b.mid_exposure_ns - a.mid_exposure_ns) / 2;
    for_each_pair(cameras_, config_, a, b, stats_,
                  [&](std::size_t ia, std::size_t ib, const Eigen::Vector3d& p, const Eigen::Matrix3d& cov) {
                    if (ia >= kMaxSeedCandidates || ib >= kMaxSeedCandidates) return;
                    const int va = view_of[0][ia];
                    const int vb = view_of[1][ib];
                    if (va < 0 || vb < 0 || n_seeds == seeds_.size()) return;
                    seeds_[n_seeds++] = {{p, cov, t_ns}, va, vb};
                    measurements_[measurement_count_++] = {p, cov, t_ns};
                  });
  } else {
    ++stats_.steps_without_pair;
  }
  stats_.measurements += measurement_count_;
  return manager_.process_views(step_ns, {views_.data(), n_views}, {seeds_.data(), n_seeds});
}

}  // namespace dartcatch::rt
