#pragma once
// Prediction-driven partial readout (docs/pipeline.md, "ROI"): after each trigger, the window
// each camera should read at the next one. From the most established trajectory's state and
// covariance at the next trigger: the projected position, its n-sigma extent, the dart's
// projected size and a margin must fit a fixed-size window, placed at even offsets inside the
// sensor. No trajectory, a prediction that does not fit, or a camera that lost the dart
// (windowed frames in a row without a candidate) -> the full frame, to search.
#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "dartcatch/drivers/camera_model.hpp"
#include "dartcatch/drivers/sensor_window.hpp"
#include "dartcatch/rt/estimator/trajectory_manager.hpp"
#include "dartcatch/rt/pipeline/live_config.hpp"
#include "dartcatch/rt/pipeline/stereo_pairing.hpp"

namespace dartcatch::rt {

// What one camera's frame of the trigger just processed showed.
struct RoiObservation {
  bool present = false;          // a usable frame arrived
  bool windowed = false;         // it was a window, not the full sensor
  bool found_candidate = false;  // the detector found something in it
};

class RoiPredictor {
 public:
  RoiPredictor(const RoiConfig& config, std::span<const CameraModel> cameras);

  // Windows for the trigger at next_trigger_ns, one per camera (the full sensor when searching).
  std::span<const SensorWindow> update(const TrajectoryManager& trajectories,
                                       std::span<const RoiObservation> seen, std::int64_t next_trigger_ns);

  const SensorWindow& full_frame(int camera) const { return full_[static_cast<std::size_t>(camera)]; }
  bool windowed(int camera) const { return windowed_[static_cast<std::size_t>(camera)]; }

  // The dart's half size used for the window (m): the flight seen from any side.
  static constexpr double kDartHalfExtentM = 0.03;

 private:
  bool place(int camera, const Eigen::Vector3d& position, const Eigen::Matrix3d& covariance,
             SensorWindow& out) const;

  RoiConfig config_;
  std::vector<CameraModel> cameras_;
  int count_;
  std::array<SensorWindow, kMaxCameras> full_{};
  std::array<SensorWindow, kMaxCameras> windows_{};
  std::array<bool, kMaxCameras> windowed_{};
  std::array<int, kMaxCameras> misses_{};
};

}  // namespace dartcatch::rt
