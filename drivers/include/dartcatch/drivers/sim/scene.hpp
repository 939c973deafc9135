#pragma once
// The simulated dart cell: world frame, dart body, throws. Deterministic by seed.
// World: origin at the bull's-eye centre on the board face, y up (gravity -y), z toward the
// thrower, x = y × z, metres; the board plane is z = 0.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "dartcatch/drivers/camera_model.hpp"

namespace dartcatch::sim {

inline constexpr double kGravity = 9.81;  // m/s², along -y

// Rigid dart, all lengths along its axis measured from the tip (metres).
struct DartGeometry {
  double tip_length = 0.030;      // steel point, tip -> barrel
  double barrel_length = 0.050;   // tungsten barrel
  double barrel_radius = 0.0035;
  double shaft_length = 0.040;    // shaft, barrel -> flight
  double shaft_radius = 0.0015;
  double flight_length = 0.040;   // flight vanes along the axis
  double flight_span = 0.016;     // each vane's radial extent
  double com_from_tip = 0.055;    // centre of mass (inside the barrel)
  double total_length() const { return tip_length + barrel_length + shaft_length + flight_length; }
  // Centre of the flight (what the detector sees), from the tip.
  double flight_centre_from_tip() const { return total_length() - 0.5 * flight_length; }
};

struct Throw {
  int id = 0;
  std::int64_t release_ns = 0;
  Eigen::Vector3d release_com = Eigen::Vector3d::Zero();  // CoM at release
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();     // CoM velocity at release
  // Axis wobble about the velocity direction: theta(t) = A e^{-t/tau} sin(2 pi f t + phase),
  // applied in two perpendicular planes (amplitudes a1, a2) -> an elliptic cone.
  double wobble_amplitude_rad[2] = {0.0, 0.0};
  double wobble_frequency_hz = 12.0;
  double wobble_decay_s = 0.3;
  double wobble_phase[2] = {0.0, 0.0};
  double roll_rad = 0.0;  // flight vane orientation about the axis at release
  double roll_rate_rad_s = 0.0;
  std::int64_t impact_ns = 0;  // when the tip crosses z = 0
  Eigen::Vector2d impact_xy = Eigen::Vector2d::Zero();
};

struct DartPose {
  Eigen::Vector3d com;
  Eigen::Vector3d axis;   // unit, from tail toward tip
  Eigen::Vector3d up;     // unit, perpendicular to axis: orientation of the first vane
  Eigen::Vector3d tip(const DartGeometry& g) const { return com + g.com_from_tip * axis; }
  Eigen::Vector3d tail(const DartGeometry& g) const {
    return com - (g.flight_centre_from_tip() - g.com_from_tip) * axis;
  }
};

// Pose at absolute time t (ns); valid for release_ns <= t (the dart flies on past the board
// plane mathematically; the renderer stops drawing it at impact).
DartPose dart_pose(const Throw& t, std::int64_t time_ns);

struct SceneConfig {
  std::uint64_t seed = 1;
  int throws = 20;
  double fps = 50.0;
  double wobble_max_deg = 5.0;      // per-throw amplitude drawn uniformly in [0, max]
  double speed_min = 5.0, speed_max = 9.0;
  double throw_distance = 2.37;     // release plane z
  double board_radius = 0.17;       // impacts scattered uniformly over this disc
  double gap_between_throws_s = 0.3;
  std::int64_t exposure_ns = 1'000'000;
  double trigger_jitter_ns = 20'000.0;          // sigma of trigger time jitter
  std::vector<double> exposure_delay_ns{15'000.0, 35'000.0};  // per camera, trigger -> exposure
  double noise_sigma = 2.0;          // sensor noise, grey levels
  int cameras = 2;
  int distractors = 0;               // dart-coloured blobs in the background, off the path
  double drop_probability = 0.0;     // per frame: missing
  int drop_camera = -1;              // drop_probability applies to this camera only (-1: to all)
  double incomplete_probability = 0.0;  // per frame: missing packets
  int width = 656, height = 490;
};

// The default rig: cameras beside the board looking toward the thrower (as in the paper);
// with 3+ cameras the extra ones go above the board.
std::vector<CameraCalibration> default_rig(const SceneConfig& config);
// Throws for the scene, each starting gap_between_throws_s after the previous impact.
std::vector<Throw> generate_throws(const SceneConfig& config, const DartGeometry& geometry);

}  // namespace dartcatch::sim
