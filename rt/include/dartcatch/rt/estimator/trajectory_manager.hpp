#pragma once
// Several trajectory hypotheses at once (the paper's multi-trajectory scheme): every
// measurement is offered to every trajectory; each trajectory takes the nearest one inside its
// gate; a measurement no trajectory takes starts a new one; a trajectory without measurements
// for too long is dropped, so one false start never blocks a real dart. Fixed capacity,
// allocation-free after construction.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <span>

#include "dartcatch/rt/estimator/ballistic_filter.hpp"
#include "dartcatch/rt/estimator/hit_predictor.hpp"
#include "dartcatch/rt/estimator/swing_filter.hpp"
#include "dartcatch/rt/estimator/view_measurement.hpp"

namespace dartcatch::rt {

struct Measurement3d {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Identity();
  std::int64_t t_ns = 0;  // when the position was true (mid-exposure)
};

// A stereo pair's triangulated point (per-camera model): it may start a trajectory, and its two
// views (indices into the step's view list) are what the start is computed from.
struct SeedPoint {
  Measurement3d point{};
  int view_a = -1;
  int view_b = -1;
};

struct TrackerConfig {
  double accel_noise_q = 0.03;         // m²/s³, white acceleration noise density (tuned: docs/estimator.md)
  double gate_chi2 = kGateChi2Dof3;
  // Per-camera model: gate on one camera's two constraints. Wider than a χ² quantile (28 is
  // 99.9999 % for 2 dof): a swinging flight's excursion runs ahead of the learnt floor, and a
  // tighter gate breaks wobbling tracks (docs/estimator.md, section 9).
  double view_gate_chi2 = 28.0;
  // Per-camera model: its own process noise. The learnt floor takes the flight's swing, so the
  // random walk of velocity only has to cover what is left (tuned: docs/estimator.md).
  double view_accel_noise_q = 0.002;
  std::int64_t max_silence_ns = 100'000'000;  // drop a trajectory this long without a measurement
  double init_speed_min = 2.0;         // m/s, plausible dart speeds for a two-point start
  double init_speed_max = 20.0;
  double min_approach_speed = 0.5;     // m/s toward the board for a hit prediction
  // Isotropic sigma (m) added to every measurement covariance: what triangulation does not
  // know about (the tail's wobble about the flight path, calibration error).
  double measurement_floor_m = 0.01;
  // The tracked point is the flight; the tip, which decides where and when the dart lands,
  // leads it along the flight path by this much (default: the simulator's dart). The flight's
  // path meets the board where the tip's does (to ~1 mm), but later by lead / speed, so the
  // predicted time of impact is moved earlier by that.
  double tip_lead_m = 0.14;
  // Per-camera model: each trajectory learns its own floor from its innovations (covariance
  // matching, docs/estimator.md section 8), starting at measurement_floor_m, an exponential
  // average with this gain per view, kept within [floor_min_m, floor_max_m]. A steady dart's
  // floor shrinks, a wobbling one's grows, so both report honest uncertainty.
  double floor_adapt_gain = 0.2;
  int floor_settle_steps = 3;  // no learning before this many measurements: the start's P dominates
  double floor_min_m = 0.0005;
  double floor_max_m = 0.05;
  // Per-camera model: the tip swings about the centre of mass's path by this fraction of the
  // flight's swing (their distances from the centre of mass: 55 / 85 mm for the simulator's
  // dart); the learnt floor times this is added to the hit covariance on each axis.
  double tip_wobble_ratio = 0.65;
  // Centre-of-mass model (tracker.model: per-camera-com; docs/estimator.md section 10). The
  // tracked point is the centre of mass; each view sees the flight centre, com_to_flight_m
  // behind it along the dart's axis, and the hit is where the tip, com_to_tip_m ahead, lands.
  // The axis comes from the views' image axes and the prior "axis = flight direction" with a
  // per-axis sigma learnt per trajectory (exponential average with wobble_adapt_gain of the
  // axis' posterior mean square deviation), starting at axis_prior_rad, at least
  // axis_prior_min_rad. Set by StereoTracker from its model.
  bool track_centre_of_mass = false;
  // Swing model (tracker.model: per-camera-swing; docs/estimator.md section 11): the state is
  // the centre of mass; each view sees the flight centre com_to_flight_m behind it along the
  // flight direction, displaced by the swing across the path, a damped oscillation in the state
  // (swing_filter.hpp); the hit is the tip's, com_to_tip_m ahead (earlier by that / speed), with
  // swing_hypotheses frequencies over [swing_f_min_hz, swing_f_max_hz] weighed by their
  // innovations, decay swing_decay (1/s) and prior sigma swing_sigma_m; the path's white
  // acceleration noise is swing_path_q. The swing's own noise is swing_noise_per_power · ω³ ·
  // the trajectory's learnt swing power (an exponential average, gain swing_power_gain per view,
  // of the best hypothesis' swing mean square): a steady dart's model gets little slack, a
  // wobbling one's more; with swing_noise_per_power 0 it is swing_q. What the model leaves
  // unexplained is learnt as the floor (start swing_floor_m, gain swing_floor_gain, at least
  // swing_floor_min_m, at most floor_max_m, after floor_settle_steps). The tip swings by
  // tip_wobble_ratio of the flight's swing, the other way.
  bool track_swing = false;
  int swing_start_measurements = 3;  // a trajectory is per-camera until it has this many (>= 3)
  double swing_start_velocity_sigma = 0.5;  // m/s per axis, and its velocity is known this well
  int swing_hypotheses = 7;
  double swing_f_min_hz = 8.0;
  double swing_f_max_hz = 20.0;
  double swing_decay = 3.3;
  double swing_sigma_m = 0.01;
  double swing_path_q = 0.00003;
  double swing_noise_per_power = 0.0005;
  double swing_power_gain = 0.2;
  double swing_q = 0.5;
  double swing_floor_m = 0.002;
  double swing_floor_gain = 0.1;
  double swing_floor_min_m = 0.0001;
  // The hit covariance is scaled by the trajectory's a-posteriori variance factor: its views'
  // mean normalised innovation squared per degree of freedom (1 if the noise model is right),
  // shrunk toward 1 by swing_variance_prior_dof pseudo degrees of freedom and kept within
  // [swing_variance_factor_min, _max]. It corrects a noise model that is too cautious for a
  // steady dart or too bold for a wobbling one.
  double swing_variance_prior_dof = 4.0;
  double swing_variance_factor_min = 0.1;
  double swing_variance_factor_max = 10.0;
  double com_to_flight_m = 0.085;
  double com_to_tip_m = 0.055;
  double axis_prior_rad = 0.1;
  double axis_prior_min_rad = 0.02;
  double axis_prior_max_rad = 0.6;
  double wobble_adapt_gain = 0.4;
  // The image axis' sigma is at least this (rad): the detector's sigma is the sampling error of
  // the blob's pixels, not how far the blob's principal axis is from the dart's (on the
  // simulator's flights, seen nearly head-on, it is often perpendicular to it: section 10).
  double image_axis_sigma_min_rad = 0.0;
};

inline constexpr std::size_t kMaxTrajectories = 16;
inline constexpr std::size_t kMaxMeasurementsPerStep = 16;
inline constexpr std::size_t kMaxViewsPerStep = 32;  // per-camera model: all cameras' detections

struct TrackPrediction {
  int track_id = 0;
  int measurements = 0;  // measurements the trajectory has used
  HitPrediction hit;
};

struct TrajectoryView {
  int id = 0;
  int measurements = 0;
  bool initialised = false;  // has position and velocity
  State6 state = State6::Zero();
  Cov6 covariance = Cov6::Zero();
  std::int64_t last_update_ns = 0;
};

class TrajectoryManager {
 public:
  explicit TrajectoryManager(const TrackerConfig& config);

  // All measurements of one time step (one trigger at step_ns; measurements carry their own
  // times). Ages out silent trajectories, then returns the hit predictions of the trajectories
  // updated in this step; valid until the next call. Measurements beyond
  // kMaxMeasurementsPerStep are ignored and counted.
  std::span<const TrackPrediction> process(std::int64_t step_ns,
                                           std::span<const Measurement3d> measurements);

  // The same step with the per-camera model (Approach 2, docs/estimator.md): every view updates
  // the initialised trajectories on its own, at its own time (views of one camera must be
  // consecutive; cameras are applied in the given order, so give them in exposure order);
  // seeds (triangulated pairs whose views nobody took) start and initialise trajectories.
  // Views beyond kMaxViewsPerStep and seeds beyond kMaxMeasurementsPerStep are ignored and
  // counted in measurements_ignored().
  std::span<const TrackPrediction> process_views(std::int64_t step_ns, std::span<const ViewMeasurement> views,
                                                 std::span<const SeedPoint> seeds);

  std::size_t trajectory_count() const;
  TrajectoryView trajectory(std::size_t index) const;
  std::uint64_t measurements_ignored() const { return ignored_; }
  std::uint64_t trajectories_started() const { return started_; }

 private:
  struct Trajectory {
    int id = 0;
    int measurements = 0;
    bool initialised = false;
    Measurement3d first{};       // the single point of a not-yet-initialised trajectory
    std::array<ViewMeasurement, 2> first_views{};  // per-camera model: the views of that point
    BallisticFilter filter{};
    std::int64_t last_update_ns = 0;
    double floor_var = 0.0;  // per-camera model: the learnt floor, m²
    double hit_extra_var = 0.0;  // per-camera model: the tip's swing, added to the hit covariance
    double wobble_var = 0.0;     // centre-of-mass model: the axis' mean square deviation per axis, rad²
    SwingBank swing{};           // swing model: the frequency hypotheses
    bool swing_started = false;  // swing model: the bank has taken over from the per-camera start
    double swing_power = 0.0;    // swing model: the learnt swing mean square per direction, m²
    double nis_sum = 0.0;        // swing model: normalised innovations squared since the floor settled
    int nis_dof = 0;             // and their degrees of freedom (2 per view)
  };

  // One step's bookkeeping per slot: the index of the measurement the slot took, or -1.
  using Taken = std::array<int, kMaxTrajectories>;

  void age_out(std::int64_t step_ns);
  int nearest_in_gate(const BallisticFilter& filter, std::span<const Measurement3d> measurements) const;
  int nearest_second_point(const Trajectory& tentative, std::span<const Measurement3d> measurements,
                           std::span<const bool> offered) const;
  void initialise(Trajectory& tentative, const Measurement3d& second) const;
  // Per-camera model: the start from the four views of both points (view_initialiser.hpp),
  // the two-point start if they do not determine the state.
  void initialise_from_seed(Trajectory& tentative, const SeedPoint& second,
                            std::span<const ViewMeasurement> views) const;
  int nearest_view_in_gate(const BallisticFilter& filter, double floor_m,
                           std::span<const ViewMeasurement> group) const;
  // Updates a trajectory with one view and adapts its floor from the innovation.
  void update_with_view(Trajectory& t, const ViewMeasurement& m) const;
  // Centre-of-mass model: one view per camera (gated at the flight centre the prior axis puts
  // it), the step's axis from their image axes, then the updates; returns the views taken.
  std::uint32_t update_centre_of_mass(Trajectory& t, std::span<const ViewMeasurement> views) const;
  // Swing model: one view per camera (gated by the best hypothesis), each updating every
  // hypothesis at its own time; returns the views taken. start_swing: the bank from a start.
  std::uint32_t update_swing(Trajectory& t, std::span<const ViewMeasurement> views) const;
  void start_swing(Trajectory& t) const;
  // Swing model: the a-posteriori variance factor of a trajectory's views (mean NIS per degree
  // of freedom), which scales its hit covariance; 1 until it has swing_variance_min_dof.
  double variance_factor(const Trajectory& t) const;
  // Centre-of-mass model: a start at the flight centre moved to the centre of mass.
  void move_start_to_centre_of_mass(Trajectory& t) const;
  // Starts a tentative trajectory at a point nobody took (both models).
  void start_tentative(std::int64_t step_ns, const Measurement3d& m, std::size_t slot);
  std::size_t make_predictions(const std::array<bool, kMaxTrajectories>& updated,
                               const std::array<bool, kMaxTrajectories>& drop);
  // Slot for a new trajectory: a free one, else the oldest not touched in this step
  // (tentative ones first); kMaxTrajectories when there is none.
  std::size_t slot_for_new(std::int64_t step_ns);
  void compact(const std::array<bool, kMaxTrajectories>& drop);

  TrackerConfig config_;
  std::array<Trajectory, kMaxTrajectories> trajectories_{};
  std::size_t count_ = 0;
  int next_id_ = 1;
  std::array<TrackPrediction, kMaxTrajectories> predictions_{};
  std::uint64_t ignored_ = 0;
  std::uint64_t started_ = 0;
};

}  // namespace dartcatch::rt
