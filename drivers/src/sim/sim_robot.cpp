// SimulatedRobot: the board's centre follows a near time-optimal, acceleration- and
// speed-limited path toward the goal, recomputed every control step. Each step applies one
// constant acceleration (exact kinematics, so the path between samples respects the limit too)
// chosen so the board can still brake to rest on the goal from the end of the step.
#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "dartcatch/drivers/sim/sim_robot.hpp"

namespace dartcatch::sim {

namespace {
constexpr double kNsPerS = 1e9;
// Below these the board counts as resting on its goal (far below anything a dart can notice).
constexpr double kRestDistanceM = 1e-12;
constexpr double kRestSpeedMps = 1e-12;
// Velocity across the line to the goal small enough to treat the motion as straight.
constexpr double kStraightSpeedMps = 1e-9;

std::int64_t floor_to_grid(std::int64_t t_ns, std::int64_t grid_ns) {
  std::int64_t q = t_ns / grid_ns;
  if (t_ns % grid_ns < 0) --q;
  return q * grid_ns;
}
}  // namespace

SimulatedRobot::SimulatedRobot(const RobotConfig& config, std::vector<Throw> throws, std::int64_t epoch_ns)
    : config_(config), throws_(std::move(throws)), epoch_ns_(epoch_ns) {
  std::stable_sort(throws_.begin(), throws_.end(),
                   [](const Throw& a, const Throw& b) { return a.impact_ns < b.impact_ns; });
  setpoint_seen_.assign(throws_.size(), 0);
  outcomes_.reserve(throws_.size());  // recording an outcome never allocates
}

int SimulatedRobot::catches() const {
  return static_cast<int>(std::count_if(outcomes_.begin(), outcomes_.end(),
                                        [](const ThrowOutcome& o) { return o.caught; }));
}

void SimulatedRobot::advance(std::int64_t now_ns, const std::optional<setpoint::Setpoint>& target) {
  if (!started_) {
    started_ = true;
    now_ns_ = now_ns;
    // Throws that landed before the robot existed met the board at home.
    while (next_throw_ < throws_.size() && epoch_ns_ + throws_[next_throw_].impact_ns <= now_ns_) {
      record_throw(throws_[next_throw_]);
    }
  }
  now_ns = std::max(now_ns, now_ns_);
  if (target) {
    const std::int64_t arrived_ns = std::clamp(target->made_ns, now_ns_, now_ns);
    integrate_to(arrived_ns);
    adopt(*target);
  }
  integrate_to(now_ns);
}

void SimulatedRobot::adopt(const setpoint::Setpoint& target) {
  target_ = target;
  // Attribute the setpoint to the throw whose impact is nearest its prediction (throws are in
  // impact order, so walk forward while the next one is nearer). A late setpoint about a throw
  // that has already landed counts for nobody.
  std::size_t i = next_throw_;
  if (i >= throws_.size()) return;
  const auto distance = [&](std::size_t k) {
    return std::llabs(epoch_ns_ + throws_[k].impact_ns - target.t_impact_ns);
  };
  while (i + 1 < throws_.size() && distance(i + 1) <= distance(i)) ++i;
  if (next_throw_ > 0 && distance(next_throw_ - 1) < distance(i)) return;
  setpoint_seen_[i] = 1;
}

Eigen::Vector2d SimulatedRobot::goal_at(std::int64_t t_ns) const {
  if (!target_ || t_ns >= target_->t_impact_ns + config_.return_after_ns) return Eigen::Vector2d::Zero();
  Eigen::Vector2d goal(target_->x_m, target_->y_m);
  const double r = goal.norm();
  if (r > config_.reach_m) goal *= config_.reach_m / r;
  return goal;
}

SimulatedRobot::Step SimulatedRobot::plan_step(std::int64_t start_ns, const Eigen::Vector2d& p0,
                                               const Eigen::Vector2d& v0) const {
  Step step;
  step.start_ns = start_ns;
  step.end_ns = floor_to_grid(start_ns, kControlStepNs) + kControlStepNs;
  step.accel_ns = step.end_ns - start_ns;
  step.p0 = p0;
  step.v0 = v0;
  const double dt = static_cast<double>(step.accel_ns) / kNsPerS;
  const double a_max = config_.max_accel_mps2;

  const Eigen::Vector2d to_goal = goal_at(start_ns) - p0;
  const double distance = to_goal.norm();
  if (distance <= kRestDistanceM && v0.norm() <= kRestSpeedMps) {
    step.accel_ns = 0;  // resting on the goal
    step.rest_at = p0;
    step.v0.setZero();
    return step;
  }
  const Eigen::Vector2d dir = distance > kRestDistanceM ? Eigen::Vector2d(to_goal / distance) : Eigen::Vector2d::Zero();
  const double v_along = v0.dot(dir);
  const double v_across = (v0 - v_along * dir).norm();

  // Landing: moving straight at the goal and able to stop on it within this step. Brake
  // uniformly so the board comes to rest exactly on the goal, then wait there.
  if (distance > kRestDistanceM && v_along > 0.0 && v_across <= kStraightSpeedMps &&
      distance - 0.5 * v_along * dt <= 0.0) {
    const double brake = v_along * v_along / (2.0 * distance);
    if (brake <= a_max * (1.0 + 1e-9)) {  // on the braking curve up to rounding
      const double stop_s = 2.0 * distance / v_along;
      step.accel_ns = std::min(step.accel_ns, static_cast<std::int64_t>(std::llround(stop_s * kNsPerS)));
      step.accel = -v0 / stop_s;
      step.rest_at = p0 + to_goal;
      return step;
    }
  }

  // The speed toward the goal to have at the end of the step: the largest from which braking
  // at a_max still stops on the goal, counting the distance this step covers on the way
  // (v_end^2 = 2 a_max (distance - (v_along + v_end) dt / 2), solved for v_end).
  const double left = distance - 0.5 * v_along * dt;
  double v_end = 0.0;
  if (left > 0.0) {
    v_end = 0.5 * (-a_max * dt + std::sqrt(a_max * a_max * dt * dt + 8.0 * a_max * left));
  }
  v_end = std::min(v_end, config_.max_speed_mps);
  Eigen::Vector2d accel = (v_end * dir - v0) / dt;
  const double a = accel.norm();
  if (a > a_max) accel *= a_max / a;  // stays on the segment v0 -> v_end*dir: speed stays <= max
  step.accel = accel;
  return step;
}

void SimulatedRobot::state_at(const Step& step, std::int64_t t_ns, Eigen::Vector2d& p, Eigen::Vector2d& v) {
  if (t_ns - step.start_ns >= step.accel_ns && step.accel_ns < step.end_ns - step.start_ns) {
    p = step.rest_at;  // landed within the step
    v.setZero();
    return;
  }
  const double tau = static_cast<double>(t_ns - step.start_ns) / kNsPerS;
  p = step.p0 + step.v0 * tau + 0.5 * step.accel * tau * tau;
  v = step.v0 + step.accel * tau;
}

void SimulatedRobot::record_throw(const Throw& t) {
  ThrowOutcome outcome;
  outcome.throw_id = t.id;
  outcome.had_setpoint = setpoint_seen_[next_throw_] != 0;
  outcome.board_at_impact = position_;
  if (have_step_) {
    Eigen::Vector2d v;
    state_at(step_, epoch_ns_ + t.impact_ns, outcome.board_at_impact, v);
  }
  outcome.miss_m = (t.impact_xy - outcome.board_at_impact).norm();
  outcome.caught = outcome.miss_m <= config_.bull_radius_m;
  outcomes_.push_back(outcome);
  ++next_throw_;
}

void SimulatedRobot::integrate_to(std::int64_t t_ns) {
  while (now_ns_ < t_ns) {
    if (!have_step_ || now_ns_ >= step_.end_ns) {
      step_ = plan_step(now_ns_, position_, velocity_);
      have_step_ = true;
    }
    const std::int64_t until = std::min(t_ns, step_.end_ns);
    while (next_throw_ < throws_.size() && epoch_ns_ + throws_[next_throw_].impact_ns <= until) {
      record_throw(throws_[next_throw_]);
    }
    now_ns_ = until;
    state_at(step_, now_ns_, position_, velocity_);
  }
}

}  // namespace dartcatch::sim
