#include "dartcatch/drivers/sim/scene.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>

#include "sim/pose.hpp"
#include "sim/random.hpp"

namespace dartcatch::sim {

namespace detail {

DartPose pose_since_release(const Throw& t, double s) {
  const Eigen::Vector3d gravity(0.0, -kGravity, 0.0);
  DartPose pose;
  pose.com = t.release_com + t.velocity * s + 0.5 * gravity * s * s;
  const Eigen::Vector3d direction = (t.velocity + gravity * s).normalized();

  // Two axes perpendicular to the flight direction; the reference is world x (the flight is
  // never along x in this cell) so the basis turns smoothly along the parabola.
  const Eigen::Vector3d ref = std::abs(direction.x()) < 0.9 ? Eigen::Vector3d::UnitX()
                                                            : Eigen::Vector3d::UnitY();
  const Eigen::Vector3d u1 = (ref - ref.dot(direction) * direction).normalized();
  const Eigen::Vector3d u2 = direction.cross(u1);

  const double envelope = std::exp(-s / t.wobble_decay_s);
  const double w = 2.0 * std::numbers::pi * t.wobble_frequency_hz * s;
  const double tilt1 = t.wobble_amplitude_rad[0] * envelope * std::sin(w + t.wobble_phase[0]);
  const double tilt2 = t.wobble_amplitude_rad[1] * envelope * std::sin(w + t.wobble_phase[1]);
  // Tilt by tilt1 about u1 (moves the axis toward u2) and by tilt2 about u2 (toward -u1):
  // the axis then traces an elliptic cone about the flight direction.
  pose.axis = (direction + std::tan(tilt1) * u2 - std::tan(tilt2) * u1).normalized();

  const Eigen::Vector3d up_ref = std::abs(pose.axis.y()) < 0.9 ? Eigen::Vector3d::UnitY()
                                                               : Eigen::Vector3d::UnitX();
  const Eigen::Vector3d r0 = (up_ref - up_ref.dot(pose.axis) * pose.axis).normalized();
  const double roll = t.roll_rad + t.roll_rate_rad_s * s;
  pose.up = std::cos(roll) * r0 + std::sin(roll) * pose.axis.cross(r0);
  return pose;
}

}  // namespace detail

DartPose dart_pose(const Throw& t, std::int64_t time_ns) {
  return detail::pose_since_release(t, static_cast<double>(time_ns - t.release_ns) * 1e-9);
}

namespace {

Eigen::Matrix3d look_at(const Eigen::Vector3d& centre, const Eigen::Vector3d& target) {
  // OpenCV camera frame: z forward, y down in the image, x right (x = y × z).
  const Eigen::Vector3d z = (target - centre).normalized();
  const Eigen::Vector3d down(0.0, -1.0, 0.0);
  const Eigen::Vector3d x = down.cross(z).normalized();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix3d r;
  r.row(0) = x.transpose();
  r.row(1) = y.transpose();
  r.row(2) = z.transpose();
  return r;
}

struct Placement {
  Eigen::Vector3d centre;
  Eigen::Vector3d target;
};

// Cameras 0 and 1 beside the board (the paper's pair), then above, below, and then around.
Placement placement(int index) {
  switch (index) {
    case 0: return {{0.45, 0.00, 0.02}, {0.0, 0.12, 1.45}};
    case 1: return {{-0.45, 0.01, 0.025}, {0.0, 0.11, 1.45}};
    case 2: return {{0.0, 0.45, 0.02}, {0.0, 0.10, 1.45}};
    case 3: return {{0.0, -0.45, 0.02}, {0.0, 0.15, 1.45}};
    default: {
      const double angle = std::numbers::pi / 4.0 + (index - 4) * std::numbers::pi / 2.0;
      return {{0.5 * std::cos(angle), 0.5 * std::sin(angle), 0.02}, {0.0, 0.12, 1.45}};
    }
  }
}

}  // namespace

std::vector<CameraCalibration> default_rig(const SceneConfig& config) {
  std::vector<CameraCalibration> rig;
  for (int i = 0; i < config.cameras; ++i) {
    // Small, fixed per-camera differences so no code can rely on identical cameras.
    const double wiggle = (i % 2 == 0 ? 1.0 : -1.0) * (1.0 + 0.3 * i);
    CameraCalibration c;
    c.image_width = config.width;
    c.image_height = config.height;
    const double fx = 700.0 + 2.5 * wiggle;
    const double fy = fx + 1.5;
    const double cx = 0.5 * (config.width - 1) + 3.0 * wiggle;
    const double cy = 0.5 * (config.height - 1) - 2.0 * wiggle;
    c.camera_matrix << fx, 0.0, cx, 0.0, fy, cy, 0.0, 0.0, 1.0;
    c.distortion = {-0.20 + 0.01 * wiggle, 0.10 - 0.005 * wiggle, 0.0008 * wiggle,
                    -0.0005 * wiggle, 0.004};
    const Placement p = placement(i);
    c.rotation = look_at(p.centre, p.target);
    c.translation = -c.rotation * p.centre;
    rig.push_back(c);
  }
  return rig;
}

namespace {

// CoM velocity of magnitude `speed` from `from` through `to` (the low, direct arc); raises the
// speed to the least feasible one when `speed` cannot reach.
Eigen::Vector3d ballistic_velocity(const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                                   double speed, double* flight_time) {
  const Eigen::Vector3d d = to - from;
  const double g = kGravity;
  const double min_speed2 = g * (d.norm() + d.y());
  double s2 = std::max(speed * speed, min_speed2 * 1.000001);
  // |d/T + g T/2 ŷ|² = s²  ->  (g²/4) u² + (g d_y - s²) u + |d|² = 0 with u = T².
  const double b = s2 - g * d.y();
  const double disc = std::max(0.0, b * b - g * g * d.squaredNorm());
  const double u = (b - std::sqrt(disc)) / (0.5 * g * g);
  const double time = std::sqrt(u);
  *flight_time = time;
  return d / time + Eigen::Vector3d(0.0, 0.5 * g * time, 0.0);
}

double tip_z(const Throw& t, const DartGeometry& g, std::int64_t ns) {
  return dart_pose(t, ns).tip(g).z();
}

void solve_impact(Throw& t, const DartGeometry& g) {
  std::int64_t lo = t.release_ns;
  std::int64_t hi = t.release_ns + 100'000'000;
  while (tip_z(t, g, hi) > 0.0) hi += 100'000'000;
  while (hi - lo > 1) {
    const std::int64_t mid = lo + (hi - lo) / 2;
    (tip_z(t, g, mid) > 0.0 ? lo : hi) = mid;
  }
  t.impact_ns = std::abs(tip_z(t, g, lo)) < std::abs(tip_z(t, g, hi)) ? lo : hi;
  const Eigen::Vector3d tip = dart_pose(t, t.impact_ns).tip(g);
  t.impact_xy = {tip.x(), tip.y()};
}

}  // namespace

std::vector<Throw> generate_throws(const SceneConfig& config, const DartGeometry& geometry) {
  std::vector<Throw> throws;
  const double period_ns = 1e9 / config.fps;
  std::int64_t release_ns = 1'000'000'000 + static_cast<std::int64_t>(std::llround(3.5 * period_ns));
  const double deg = std::numbers::pi / 180.0;
  for (int k = 0; k < config.throws; ++k) {
    detail::Rng rng(detail::hash_key({config.seed, detail::tag(detail::Stream::throws),
                                      static_cast<std::uint64_t>(k)}));
    Throw t;
    t.id = k;
    t.release_ns = release_ns;
    t.release_com = {rng.uniform(-0.15, 0.15), rng.uniform(-0.05, 0.25), config.throw_distance};
    const double radius = config.board_radius * std::sqrt(rng.uniform());
    const double angle = rng.uniform(0.0, 2.0 * std::numbers::pi);
    const Eigen::Vector3d target(radius * std::cos(angle), radius * std::sin(angle), 0.0);
    const double speed = rng.uniform(config.speed_min, config.speed_max);
    t.wobble_amplitude_rad[0] = rng.uniform(0.0, config.wobble_max_deg) * deg;
    t.wobble_amplitude_rad[1] = rng.uniform(0.0, config.wobble_max_deg) * deg;
    t.wobble_frequency_hz = rng.uniform(8.0, 20.0);
    t.wobble_decay_s = rng.uniform(0.15, 0.5);
    t.wobble_phase[0] = rng.uniform(0.0, 2.0 * std::numbers::pi);
    t.wobble_phase[1] = rng.uniform(0.0, 2.0 * std::numbers::pi);
    t.roll_rad = rng.uniform(0.0, 2.0 * std::numbers::pi);
    t.roll_rate_rad_s = rng.uniform(-30.0, 30.0);

    // The tip leads the CoM by com_from_tip along the axis; aim the CoM at the point behind
    // the target along the (wobble-free) arrival direction, refined a few times.
    Eigen::Vector3d axis = (target - t.release_com).normalized();
    for (int iteration = 0; iteration < 8; ++iteration) {
      const Eigen::Vector3d aim = target - geometry.com_from_tip * axis;
      double time = 0.0;
      t.velocity = ballistic_velocity(t.release_com, aim, speed, &time);
      axis = (t.velocity + Eigen::Vector3d(0.0, -kGravity * time, 0.0)).normalized();
    }
    solve_impact(t, geometry);
    throws.push_back(t);
    release_ns = t.impact_ns + static_cast<std::int64_t>(std::llround(config.gap_between_throws_s * 1e9));
  }
  return throws;
}

}  // namespace dartcatch::sim
