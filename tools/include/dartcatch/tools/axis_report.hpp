#pragma once
// How well the dart's 3D axis comes out of the detector's image axes (rt/estimator/dart_axis.hpp)
// on a recording with truth: per trigger and true dart, the candidates nearest to the true
// flight centre in cameras 0 and 1, their planes intersected without a prior and with the
// flight-direction prior, and each compared with the true axis (tip − tail). The flight direction
// is the true centre of mass' velocity (finite differences of the truth), i.e. the best a tracker
// could give; what the axis adds over it is the comparison with "axis = flight direction".
#include <cstdint>
#include <string>
#include <vector>

#include "dartcatch/drivers/camera_model.hpp"
#include "dartcatch/drivers/recording.hpp"
#include "dartcatch/rt/stereo_tracker.hpp"

namespace dartcatch::tools {

struct AxisSample {
  int throw_id = 0;
  std::int64_t seq = 0;
  double depth_m = 0.0;             // the true flight centre's distance from the board (z)
  double wobble_deg = 0.0;          // true axis vs flight direction: the error of "axis = flight direction"
  double two_view_deg = -1.0;       // planes of both cameras, no prior (-1: not determined)
  double two_view_nees = 0.0;
  double with_prior_deg = 0.0;      // planes and the prior
  double with_prior_nees = 0.0;
  double image_error_deg[2] = {0.0, 0.0};  // detected image angle vs the true axis' image angle
  double image_sigma_deg[2] = {0.0, 0.0};  // the detector's stated sigma
};

struct AxisReport {
  double prior_sigma_deg = 0.0;
  std::uint64_t truth_rows = 0;
  std::uint64_t without_both_views = 0;  // no usable candidate near the truth in camera 0 or 1
  std::vector<AxisSample> samples;
};

// Collects samples trigger by trigger (a ReplayTriggerHook's body).
class AxisReporter {
 public:
  explicit AxisReporter(double prior_sigma_rad, double match_radius_px = 12.0);
  void observe(const Recording& recording, const TriggerRow& trigger, std::span<const rt::CameraDetections> cams);
  const AxisReport& report() const { return report_; }

 private:
  double prior_sigma_rad_;
  double match_radius_px_;
  std::vector<CameraModel> models_;
  AxisReport report_;
};

// A diagnostic stand-in for an ideal orientation sensor: every candidate within match_radius_px
// of a true flight centre's image gets the true axis' image angle plus Gaussian noise of
// `sigma_rad` (deterministic by seed), stated as its axis_sigma. What the centre-of-mass model
// would give if the image axis were measured that well (docs/estimator.md, section 10).
class TruthAxes {
 public:
  explicit TruthAxes(double sigma_rad, std::uint64_t seed = 1, double match_radius_px = 12.0);
  void rewrite(const Recording& recording, const TriggerRow& trigger, std::size_t camera,
               std::vector<rt::Candidate>& candidates);

 private:
  double sigma_rad_;
  double match_radius_px_;
  std::uint64_t state_;
  std::vector<CameraModel> models_;
};

// Median / p90 of each error and the mean NEES, as lines for the console.
std::string format_axis_report(const AxisReport& report);
// One row per sample.
Result<void> write_axis_samples(const std::string& path, const AxisReport& report);

}  // namespace dartcatch::tools
