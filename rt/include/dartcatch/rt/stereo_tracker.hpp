#pragma once
// The per-trigger estimation stage, shared by offline replay and the live pipeline, with one of
// two measurement models (docs/estimator.md):
// - viewline midpoint (the paper's Approach 1): every candidate pair of cameras 0 and 1 is
//   triangulated (the gap test rejects pairs that saw different things) and the 3D points go to
//   the multi-trajectory tracker;
// - per camera (Approach 2): every camera's candidates update the trajectories on their own, as
//   two plane constraints at that camera's exposure time; triangulated pairs of cameras 0 and 1
//   only start new trajectories. Any number of cameras; a frame without its partner still counts.
// Construction allocates; process() does not.
#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include "dartcatch/drivers/camera_model.hpp"
#include "dartcatch/rt/detector/candidate.hpp"
#include "dartcatch/rt/estimator/trajectory_manager.hpp"

namespace dartcatch::rt {

// per_camera_com: the per-camera constraints, tracking the centre of mass with the dart's axis
// from the blobs' image axes (docs/estimator.md, section 10).
// per_camera_swing: the per-camera constraints with the flight's swing as a damped-oscillation
// state, one filter per frequency hypothesis (docs/estimator.md, section 11).
enum class MeasurementModel { viewline_midpoint, per_camera, per_camera_com, per_camera_swing };

std::optional<MeasurementModel> parse_measurement_model(std::string_view name);
std::string_view measurement_model_name(MeasurementModel model);
inline constexpr std::string_view kMeasurementModelChoices = "viewline-midpoint, per-camera, per-camera-com, per-camera-swing";

struct StereoConfig {
  // Per camera by default: better on every scene of docs/estimator.md, section 9.
  MeasurementModel model = MeasurementModel::per_camera_swing;
  double max_gap_m = 0.02;  // viewlines further apart than this saw different things
  // Working volume in front of the board; triangulations outside are not darts.
  Eigen::Vector3d volume_min{-1.5, -1.5, 0.02};
  Eigen::Vector3d volume_max{1.5, 2.0, 3.5};
  TrackerConfig tracker{};
};

// One camera's contribution to a trigger. `usable` is false for missing/incomplete frames.
struct CameraDetections {
  std::span<const Candidate> candidates;
  std::int64_t mid_exposure_ns = 0;
  bool usable = false;
};

struct StereoStats {
  std::uint64_t steps = 0;
  std::uint64_t steps_without_pair = 0;  // a camera's frame was unusable
  std::uint64_t candidates_clipped = 0;  // cut by the window's edge: not triangulated
  std::uint64_t pairs_tried = 0;
  std::uint64_t pairs_rejected_gap = 0;
  std::uint64_t pairs_rejected_volume = 0;
  std::uint64_t measurements = 0;      // triangulated points (per-camera model: seeds)
  std::uint64_t view_measurements = 0;  // per-camera model: detections made into constraints
  std::uint64_t views_rejected = 0;     // per-camera model: pixel covariance or lens not invertible
  std::uint64_t views_over_capacity = 0;  // per-camera model: beyond kMaxViewsPerStep
};

class StereoTracker {
 public:
  // Approach 1 uses the first two cameras of the rig; the per-camera model all of them.
  StereoTracker(std::vector<CameraModel> cameras, const StereoConfig& config);

  // step_ns: the trigger time of this step.
  std::span<const TrackPrediction> process(std::int64_t step_ns,
                                           std::span<const CameraDetections> per_camera);

  const StereoStats& stats() const { return stats_; }
  const TrajectoryManager& trajectories() const { return manager_; }
  std::span<const Measurement3d> last_measurements() const { return {measurements_.data(), measurement_count_}; }

 private:
  std::span<const TrackPrediction> process_per_camera(std::int64_t step_ns,
                                                      std::span<const CameraDetections> per_camera);

  std::vector<CameraModel> cameras_;
  StereoConfig config_;
  TrajectoryManager manager_;
  std::array<Measurement3d, kMaxMeasurementsPerStep> measurements_{};
  std::size_t measurement_count_ = 0;
  std::array<ViewMeasurement, kMaxViewsPerStep> views_{};
  std::array<SeedPoint, kMaxMeasurementsPerStep> seeds_{};
  StereoStats stats_{};
};

}  // namespace dartcatch::rt
