#pragma once
// The per-trigger estimation stage: detections of both cameras -> viewline-midpoint
// triangulation of every candidate pair (gap test rejects pairs that saw different things) ->
// multi-trajectory tracker -> hit predictions. Shared by offline replay and the live pipeline.
// Construction allocates; process() does not.
#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "dartcatch/drivers/camera_model.hpp"
#include "dartcatch/rt/detector/candidate.hpp"
#include "dartcatch/rt/estimator/trajectory_manager.hpp"

namespace dartcatch::rt {

struct StereoConfig {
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
  std::uint64_t measurements = 0;
};

class StereoTracker {
 public:
  // Approach 1 uses the first two cameras of the rig.
  StereoTracker(std::vector<CameraModel> cameras, const StereoConfig& config);

  // step_ns: the trigger time of this step.
  std::span<const TrackPrediction> process(std::int64_t step_ns,
                                           std::span<const CameraDetections> per_camera);

  const StereoStats& stats() const { return stats_; }
  const TrajectoryManager& trajectories() const { return manager_; }
  std::span<const Measurement3d> last_measurements() const { return {measurements_.data(), measurement_count_}; }

 private:
  std::vector<CameraModel> cameras_;
  StereoConfig config_;
  TrajectoryManager manager_;
  std::array<Measurement3d, kMaxMeasurementsPerStep> measurements_{};
  std::size_t measurement_count_ = 0;
  StereoStats stats_{};
};

}  // namespace dartcatch::rt
