#include "dartcatch/rt/pipeline/roi_predictor.hpp"

#include <algorithm>
#include <cmath>

#include "dartcatch/rt/estimator/ballistic_filter.hpp"

namespace dartcatch::rt {

RoiPredictor::RoiPredictor(const RoiConfig& config, std::span<const CameraModel> cameras)
    : config_(config), cameras_(cameras.begin(), cameras.end()),
      count_(std::min(static_cast<int>(cameras.size()), kMaxCameras)) {
  for (int c = 0; c < count_; ++c) {
    const CameraCalibration& cal = cameras_[static_cast<std::size_t>(c)].calibration();
    full_[static_cast<std::size_t>(c)] = SensorWindow{0, 0, cal.image_width, cal.image_height};
    windows_[static_cast<std::size_t>(c)] = full_[static_cast<std::size_t>(c)];
  }
}

namespace {

// Even offset for a window of `size` centred at `centre`, kept inside [0, sensor).
int even_offset(double centre, int size, int sensor) {
  int start = static_cast<int>(std::floor(centre - 0.5 * size));
  start -= start & 1;
  const int last = (sensor - size) & ~1;
  return std::clamp(start, 0, std::max(last, 0));
}

}  // namespace

bool RoiPredictor::place(int camera, const Eigen::Vector3d& position, const Eigen::Matrix3d& covariance,
                         SensorWindow& out) const {
  const CameraModel& model = cameras_[static_cast<std::size_t>(camera)];
  const SensorWindow& full = full_[static_cast<std::size_t>(camera)];
  if (config_.width > full.width || config_.height > full.height) return false;
  const auto centre = model.project(position);
  if (!centre) return false;
  // The dart's projected half size: the largest image offset of a point kDartHalfExtentM away
  // along any world axis.
  double dart_px = 0.0;
  for (int axis = 0; axis < 3; ++axis) {
    const auto moved = model.project(position + kDartHalfExtentM * Eigen::Vector3d::Unit(axis));
    if (!moved) return false;
    dart_px = std::max(dart_px, (*moved - *centre).norm());
  }
  const Eigen::Matrix<double, 2, 3> j = model.projection_jacobian(position);
  const Eigen::Matrix2d pixel_cov = j * covariance * j.transpose();
  const double half_x = config_.sigma_scale * std::sqrt(std::max(pixel_cov(0, 0), 0.0)) + dart_px + config_.margin_px;
  const double half_y = config_.sigma_scale * std::sqrt(std::max(pixel_cov(1, 1), 0.0)) + dart_px + config_.margin_px;
  if (2.0 * half_x > config_.width || 2.0 * half_y > config_.height) return false;
  // A prediction off the sensor by more than the window: nothing to read there.
  if (centre->x() < -half_x || centre->y() < -half_y || centre->x() > full.width + half_x ||
      centre->y() > full.height + half_y) {
    return false;
  }
  out = SensorWindow{even_offset(centre->x(), config_.width, full.width),
                     even_offset(centre->y(), config_.height, full.height), config_.width, config_.height};
  return true;
}

std::span<const SensorWindow> RoiPredictor::update(const TrajectoryManager& trajectories,
                                                   std::span<const RoiObservation> seen,
                                                   std::int64_t next_trigger_ns) {
  for (int c = 0; c < count_ && c < static_cast<int>(seen.size()); ++c) {
    const RoiObservation& o = seen[static_cast<std::size_t>(c)];
    auto& misses = misses_[static_cast<std::size_t>(c)];
    if (!o.present) continue;
    if (o.found_candidate) {
      misses = 0;
    } else if (o.windowed) {
      ++misses;
    }
  }

  // The most established trajectory: initialised, most measurements, newest on a tie.
  int best = -1;
  TrajectoryView chosen;
  for (std::size_t k = 0; k < trajectories.trajectory_count(); ++k) {
    const TrajectoryView v = trajectories.trajectory(k);
    if (!v.initialised) continue;
    if (best < 0 || v.measurements > chosen.measurements ||
        (v.measurements == chosen.measurements && v.last_update_ns > chosen.last_update_ns)) {
      best = static_cast<int>(k);
      chosen = v;
    }
  }

  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  const bool predicted = config_.enabled && best >= 0;
  if (predicted) {
    const double h = 1e-9 * static_cast<double>(next_trigger_ns - chosen.last_update_ns);
    const Eigen::Matrix<double, 6, 6> f = transition_matrix(h);
    const State6 x = f * chosen.state + gravity_input(h);
    const Cov6 p = f * chosen.covariance * f.transpose();
    position = x.head<3>();
    covariance = p.topLeftCorner<3, 3>();
  }
  for (int c = 0; c < count_; ++c) {
    const auto i = static_cast<std::size_t>(c);
    SensorWindow w = full_[i];
    const bool lost = misses_[i] >= std::max(config_.lost_after_frames, 1);
    windowed_[i] = predicted && !lost && place(c, position, covariance, w);
    windows_[i] = windowed_[i] ? w : full_[i];
  }
  return {windows_.data(), static_cast<std::size_t>(count_)};
}

}  // namespace dartcatch::rt
