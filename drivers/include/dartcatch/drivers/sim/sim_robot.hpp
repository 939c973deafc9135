#pragma once
// The robot that carries the board, simulated: it steers the board's centre in the board plane
// toward the latest setpoint with acceleration and speed limits (6 g by default, as in the
// paper), and when each throw's dart reaches the board it records whether the dart hit the
// moved board's bull.
#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <vector>

#include "dartcatch/drivers/setpoint/setpoint.hpp"
#include "dartcatch/drivers/sim/scene.hpp"

namespace dartcatch::sim {

struct RobotConfig {
  double max_accel_mps2 = 6.0 * kGravity;
  double max_speed_mps = 3.0;
  double reach_m = 0.30;        // the board centre stays within this radius of home (0, 0)
  double bull_radius_m = 0.0159;  // outer bull (31.8 mm diameter): a dart inside it is a catch
  // After a setpoint's predicted impact time has passed by this much, the board goes home.
  std::int64_t return_after_ns = 200'000'000;
};

struct ThrowOutcome {
  int throw_id = 0;
  // A setpoint arrived before the impact whose predicted impact time was nearer this throw than
  // any other throw still to come (the setpoint was about this throw).
  bool had_setpoint = false;
  bool caught = false;         // the tip hit within bull_radius_m of the board's centre
  double miss_m = 0.0;         // tip impact point to board centre at impact
  Eigen::Vector2d board_at_impact = Eigen::Vector2d::Zero();
};

class SimulatedRobot {
 public:
  // `throws` are in scene time; scene time 0 is host `epoch_ns`.
  SimulatedRobot(const RobotConfig& config, std::vector<Throw> throws, std::int64_t epoch_ns);

  // Advances the board to host time `now_ns` (>= the previous call), steering toward `target`
  // when given (it replaces the previous target). Records the outcome of every throw whose
  // impact time lies in the step.
  // The setpoint takes effect at its made_ns clamped into [previous call, now_ns] (so a robot
  // thread reacts to it from when it was made, never before), and the motion toward it starts
  // at the next control step (every kControlStepNs on a fixed host-time grid, which makes the
  // motion independent of how the caller splits time into advance() calls).
  void advance(std::int64_t now_ns, const std::optional<setpoint::Setpoint>& target);

  static constexpr std::int64_t kControlStepNs = 250'000;

  Eigen::Vector2d board_position() const { return position_; }
  Eigen::Vector2d board_velocity() const { return velocity_; }
  const std::vector<ThrowOutcome>& outcomes() const { return outcomes_; }
  int catches() const;

 private:
  RobotConfig config_;
  std::vector<Throw> throws_;
  std::int64_t epoch_ns_;
  std::int64_t now_ns_ = 0;
  bool started_ = false;
  std::size_t next_throw_ = 0;
  std::optional<setpoint::Setpoint> target_;
  // One control step: from the state at start_ns, constant acceleration until
  // start_ns + accel_ns, then at rest at `rest_at` (when it lands on the goal within the step).
  struct Step {
    std::int64_t start_ns = 0, end_ns = 0, accel_ns = 0;
    Eigen::Vector2d p0 = Eigen::Vector2d::Zero(), v0 = Eigen::Vector2d::Zero();
    Eigen::Vector2d accel = Eigen::Vector2d::Zero(), rest_at = Eigen::Vector2d::Zero();
  };
  void integrate_to(std::int64_t t_ns);
  void adopt(const setpoint::Setpoint& target);
  void record_throw(const Throw& t);
  Eigen::Vector2d goal_at(std::int64_t t_ns) const;
  Step plan_step(std::int64_t start_ns, const Eigen::Vector2d& p0, const Eigen::Vector2d& v0) const;
  static void state_at(const Step& step, std::int64_t t_ns, Eigen::Vector2d& p, Eigen::Vector2d& v);

  Step step_;
  bool have_step_ = false;
  std::vector<char> setpoint_seen_;  // per throw (impact order): a setpoint was attributed to it
  Eigen::Vector2d position_ = Eigen::Vector2d::Zero();
  Eigen::Vector2d velocity_ = Eigen::Vector2d::Zero();
  std::vector<ThrowOutcome> outcomes_;
};

}  // namespace dartcatch::sim
