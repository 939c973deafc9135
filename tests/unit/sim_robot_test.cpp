// SimulatedRobot: catch criterion, reachability under the acceleration limit, the limits
// themselves (checked numerically on sampled positions), reach clamp, return home, independence
// from how time is split into advance() calls; SimRobotThread: runs on its own with a sink.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <ctime>
#include <thread>

#include "allocation_counter.hpp"
#include "dartcatch/drivers/setpoint/setpoint_sink.hpp"
#include "dartcatch/drivers/sim/sim_robot.hpp"
#include "dartcatch/drivers/sim/sim_robot_thread.hpp"

namespace {

using dartcatch::setpoint::InProcessSink;
using dartcatch::setpoint::Setpoint;
using dartcatch::sim::RobotConfig;
using dartcatch::sim::SimRobotThread;
using dartcatch::sim::SimulatedRobot;
using dartcatch::sim::Throw;
using Eigen::Vector2d;

constexpr std::int64_t kMs = 1'000'000;
constexpr std::int64_t kEpoch = 5'000'000 * kMs;  // host time of scene time 0

Throw make_throw(int id, std::int64_t impact_scene_ns, Vector2d xy) {
  Throw t;
  t.id = id;
  t.impact_ns = impact_scene_ns;
  t.release_ns = impact_scene_ns - 400 * kMs;
  t.impact_xy = xy;
  return t;
}

Setpoint make_target(Vector2d xy, std::int64_t t_impact_host, std::int64_t made_host) {
  Setpoint s;
  s.x_m = xy.x();
  s.y_m = xy.y();
  s.t_impact_ns = t_impact_host;
  s.made_ns = made_host;
  return s;
}

// Advances in `step_ns` steps from the robot's current time (host `from`) to `to`.
void run(SimulatedRobot& robot, std::int64_t from, std::int64_t to, std::int64_t step_ns) {
  for (std::int64_t t = from + step_ns; t < to; t += step_ns) robot.advance(t, std::nullopt);
  robot.advance(to, std::nullopt);
}

TEST(SimulatedRobot, WithoutSetpointsOnlyThrowsNearHomeAreCaught) {
  // Given out of impact order on purpose: outcomes come in impact order.
  SimulatedRobot robot(RobotConfig{},
                       {make_throw(2, 300 * kMs, {0.010, -0.008}), make_throw(1, 100 * kMs, {0.1, 0.0})}, kEpoch);
  robot.advance(kEpoch, std::nullopt);
  run(robot, kEpoch, kEpoch + 500 * kMs, kMs);
  const auto& o = robot.outcomes();
  ASSERT_EQ(o.size(), 2U);
  EXPECT_EQ(o[0].throw_id, 1);
  EXPECT_FALSE(o[0].caught);
  EXPECT_FALSE(o[0].had_setpoint);
  EXPECT_NEAR(o[0].miss_m, 0.1, 1e-12);
  EXPECT_EQ(o[1].throw_id, 2);
  EXPECT_TRUE(o[1].caught);
  EXPECT_FALSE(o[1].had_setpoint);
  EXPECT_NEAR(o[1].miss_m, std::hypot(0.010, 0.008), 1e-12);
  EXPECT_EQ(robot.catches(), 1);
}

TEST(SimulatedRobot, EarlySetpointIsCaught) {
  const Vector2d hit(0.1, 0.05);
  SimulatedRobot robot(RobotConfig{}, {make_throw(1, 300 * kMs, hit)}, kEpoch);
  robot.advance(kEpoch, make_target(hit, kEpoch + 300 * kMs, kEpoch));
  run(robot, kEpoch, kEpoch + 400 * kMs, kMs);
  ASSERT_EQ(robot.outcomes().size(), 1U);
  const auto& o = robot.outcomes()[0];
  EXPECT_TRUE(o.had_setpoint);
  EXPECT_TRUE(o.caught);
  EXPECT_LT(o.miss_m, 1e-9);  // at rest on the target, no overshoot left
  EXPECT_EQ(robot.catches(), 1);
}

TEST(SimulatedRobot, LateSetpointMissesWithTheBoardPartWay) {
  const Vector2d hit(0.2, 0.0);
  const RobotConfig config;
  SimulatedRobot robot(config, {make_throw(1, 300 * kMs, hit)}, kEpoch);
  robot.advance(kEpoch, std::nullopt);
  run(robot, kEpoch, kEpoch + 250 * kMs, kMs);
  robot.advance(kEpoch + 250 * kMs, make_target(hit, kEpoch + 300 * kMs, kEpoch + 250 * kMs));
  run(robot, kEpoch + 250 * kMs, kEpoch + 320 * kMs, kMs);
  ASSERT_EQ(robot.outcomes().size(), 1U);
  const auto& o = robot.outcomes()[0];
  EXPECT_TRUE(o.had_setpoint);
  EXPECT_FALSE(o.caught);
  // 50 ms is less than the time to the braking point (sqrt(0.2 m / a) = 58 ms): the board has
  // accelerated all the way, covering a t^2 / 2 = 73.6 mm.
  const double expected_x = 0.5 * config.max_accel_mps2 * 0.05 * 0.05;
  EXPECT_NEAR(o.board_at_impact.x(), expected_x, 1e-3);
  EXPECT_GT(o.board_at_impact.x(), 0.0);
  EXPECT_LT(o.board_at_impact.x(), hit.x());
  EXPECT_NEAR(o.board_at_impact.y(), 0.0, 1e-12);
  EXPECT_NEAR(o.miss_m, hit.x() - o.board_at_impact.x(), 1e-12);
}

TEST(SimulatedRobot, MotionRespectsAccelerationAndSpeedLimits) {
  const RobotConfig config;
  SimulatedRobot robot(config, {}, kEpoch);
  const Vector2d first(0.28, -0.1), second(-0.15, 0.2);
  robot.advance(kEpoch, make_target(first, kEpoch + 400 * kMs, kEpoch));
  std::vector<Vector2d> samples{robot.board_position()};
  double max_speed = 0.0;
  for (int ms = 1; ms <= 900; ++ms) {
    std::optional<Setpoint> target;
    // Change the goal while the board is moving fast: the sideways velocity must be shed
    // within the same acceleration budget.
    if (ms == 60) target = make_target(second, kEpoch + 400 * kMs, kEpoch + 60 * kMs);
    robot.advance(kEpoch + ms * kMs, target);
    samples.push_back(robot.board_position());
    const double speed = robot.board_velocity().norm();
    EXPECT_LE(speed, config.max_speed_mps * (1 + 1e-12)) << "at " << ms << " ms";
    max_speed = std::max(max_speed, speed);
    if (ms == 399) {
      EXPECT_LT((robot.board_position() - second).norm(), 1e-9);
    }
  }
  const double h = 1e-3;
  double max_accel = 0.0;
  for (std::size_t k = 1; k + 1 < samples.size(); ++k) {
    const double accel = (samples[k + 1] - 2.0 * samples[k] + samples[k - 1]).norm() / (h * h);
    EXPECT_LE(accel, config.max_accel_mps2 * (1 + 1e-6)) << "at " << k << " ms";
    EXPECT_LE((samples[k + 1] - samples[k]).norm() / h, config.max_speed_mps * (1 + 1e-9)) << "at " << k << " ms";
    max_accel = std::max(max_accel, accel);
  }
  // Near time-optimal: it does use the limits.
  EXPECT_GT(max_accel, 0.95 * config.max_accel_mps2);
  EXPECT_GT(max_speed, 0.999 * config.max_speed_mps);
  EXPECT_LT(robot.board_position().norm(), 1e-9);  // home again after t_impact + return_after
}

// The figures quoted in docs/robot.md: rest to rest at 6 g (and 3 m/s) takes 82.4 ms for
// 10 cm and 117.6 ms for 20 cm (the paper: 0.2 m in 120 ms).
TEST(SimulatedRobot, MoveTimesMatchTheDocumentedFigures) {
  const auto arrival_ms = [](double distance) {
    SimulatedRobot robot(RobotConfig{}, {}, kEpoch);
    robot.advance(kEpoch, make_target({0.0, distance}, kEpoch + 10'000 * kMs, kEpoch));
    const std::int64_t step = 100'000;  // 0.1 ms resolution
    for (std::int64_t t = kEpoch + step; t < kEpoch + 1000 * kMs; t += step) {
      robot.advance(t, std::nullopt);
      if (std::abs(robot.board_position().y() - distance) < 1e-6 && robot.board_velocity().norm() < 1e-6) {
        return static_cast<double>(t - kEpoch) / kMs;
      }
    }
    return -1.0;
  };
  EXPECT_NEAR(arrival_ms(0.10), 82.44, 0.5);
  EXPECT_NEAR(arrival_ms(0.20), 117.64, 0.5);
}

TEST(SimulatedRobot, TargetIsClampedToTheReach) {
  RobotConfig config;
  config.reach_m = 0.3;
  SimulatedRobot robot(config, {}, kEpoch);
  robot.advance(kEpoch, make_target({0.5, 0.5}, kEpoch + 2000 * kMs, kEpoch));
  run(robot, kEpoch, kEpoch + 1000 * kMs, kMs);
  EXPECT_NEAR(robot.board_position().norm(), 0.3, 1e-9);
  EXPECT_NEAR(robot.board_position().x(), robot.board_position().y(), 1e-9);
}

TEST(SimulatedRobot, ReturnsHomeAfterThePredictedImpact) {
  const RobotConfig config;
  SimulatedRobot robot(config, {}, kEpoch);
  const std::int64_t t_impact = kEpoch + 200 * kMs;
  robot.advance(kEpoch, make_target({0.1, 0.0}, t_impact, kEpoch));
  run(robot, kEpoch, t_impact + config.return_after_ns - kMs, kMs);
  EXPECT_NEAR(robot.board_position().x(), 0.1, 1e-9);  // still waiting at the target
  run(robot, t_impact + config.return_after_ns - kMs, t_impact + config.return_after_ns + 300 * kMs, kMs);
  EXPECT_LT(robot.board_position().norm(), 1e-9);
  EXPECT_LT(robot.board_velocity().norm(), 1e-9);
}

TEST(SimulatedRobot, OneBigStepMatchesManySmallOnes) {
  const std::vector<Throw> throws{make_throw(1, 100 * kMs, {0.05, 0.05}), make_throw(2, 250 * kMs, {0.1, -0.05}),
                                  make_throw(3, 600 * kMs, {-0.1, 0.0})};
  const Setpoint target = make_target({0.1, -0.05}, kEpoch + 250 * kMs, kEpoch);
  SimulatedRobot jump(RobotConfig{}, throws, kEpoch), steps(RobotConfig{}, throws, kEpoch);
  jump.advance(kEpoch, target);
  jump.advance(kEpoch + 1000 * kMs, std::nullopt);
  steps.advance(kEpoch, target);
  run(steps, kEpoch, kEpoch + 1000 * kMs, 370'000);  // off the control grid on purpose

  ASSERT_EQ(jump.outcomes().size(), 3U);  // every throw the jump crossed
  ASSERT_EQ(steps.outcomes().size(), 3U);
  for (std::size_t i = 0; i < 3; ++i) {
    const auto& a = jump.outcomes()[i];
    const auto& b = steps.outcomes()[i];
    EXPECT_EQ(a.throw_id, b.throw_id);
    EXPECT_EQ(a.caught, b.caught);
    EXPECT_EQ(a.had_setpoint, b.had_setpoint);
    EXPECT_LT((a.board_at_impact - b.board_at_impact).norm(), 1e-9);
  }
  // Throw 1 met the board on its way (not home, not at the target); throw 2 was caught.
  EXPECT_GT(jump.outcomes()[0].board_at_impact.norm(), 0.01);
  EXPECT_TRUE(jump.outcomes()[1].caught);
  EXPECT_LT((jump.board_position() - steps.board_position()).norm(), 1e-9);
}

TEST(SimulatedRobot, SetpointsAreAttributedToTheThrowTheyPredict) {
  const std::vector<Throw> throws{make_throw(1, 300 * kMs, {0.05, 0.0}), make_throw(2, 900 * kMs, {-0.05, 0.0})};
  // A setpoint about throw 1 that arrives after it landed counts for no throw.
  SimulatedRobot late_only(RobotConfig{}, throws, kEpoch);
  late_only.advance(kEpoch, std::nullopt);
  run(late_only, kEpoch, kEpoch + 310 * kMs, kMs);
  late_only.advance(kEpoch + 310 * kMs, make_target({0.05, 0.0}, kEpoch + 300 * kMs, kEpoch + 310 * kMs));
  run(late_only, kEpoch + 310 * kMs, kEpoch + 1000 * kMs, kMs);
  ASSERT_EQ(late_only.outcomes().size(), 2U);
  EXPECT_FALSE(late_only.outcomes()[0].had_setpoint);
  EXPECT_FALSE(late_only.outcomes()[1].had_setpoint);

  SimulatedRobot both(RobotConfig{}, throws, kEpoch);
  both.advance(kEpoch, std::nullopt);
  run(both, kEpoch, kEpoch + 310 * kMs, kMs);
  both.advance(kEpoch + 310 * kMs, make_target({0.05, 0.0}, kEpoch + 300 * kMs, kEpoch + 310 * kMs));
  run(both, kEpoch + 310 * kMs, kEpoch + 500 * kMs, kMs);
  both.advance(kEpoch + 500 * kMs, make_target({-0.05, 0.0}, kEpoch + 900 * kMs, kEpoch + 500 * kMs));
  run(both, kEpoch + 500 * kMs, kEpoch + 1000 * kMs, kMs);
  ASSERT_EQ(both.outcomes().size(), 2U);
  EXPECT_FALSE(both.outcomes()[0].had_setpoint);
  EXPECT_TRUE(both.outcomes()[1].had_setpoint);
  EXPECT_TRUE(both.outcomes()[1].caught);
}

TEST(SimulatedRobot, AdvanceDoesNotAllocate) {
  std::vector<Throw> throws;
  for (int i = 0; i < 20; ++i) throws.push_back(make_throw(i, (100 + 50 * i) * kMs, {0.01 * i, -0.005 * i}));
  SimulatedRobot robot(RobotConfig{}, throws, kEpoch);
  robot.advance(kEpoch, std::nullopt);
  const long before = dartcatch::test::allocation_count();
  for (int ms = 1; ms <= 1200; ++ms) {
    std::optional<Setpoint> target;
    if (ms % 50 == 0) target = make_target({0.01 * (ms / 50), 0.0}, kEpoch + (ms + 100) * kMs, kEpoch + ms * kMs);
    robot.advance(kEpoch + ms * kMs, target);
  }
  EXPECT_EQ(dartcatch::test::allocation_count() - before, 0);
  EXPECT_EQ(robot.outcomes().size(), throws.size());
}

std::int64_t monotonic_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

// Polls `done` for up to 10 s (a generous bound, not a timing assertion).
template <class F>
bool wait_for(F done) {
  for (int i = 0; i < 10'000 && !done(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  return done();
}

TEST(SimRobotThread, CatchesThrowsFromSetpointsOfferedOnAnotherThread) {
  InProcessSink sink;
  const std::int64_t epoch = monotonic_ns();
  const Vector2d hit1(0.1, 0.05), hit2(-0.08, 0.03);
  std::atomic<bool> setup_ran{false};
  dartcatch::sim::SimRobotThreadConfig config;
  config.on_thread_start = [&] { setup_ran.store(true); };
  SimRobotThread robot(RobotConfig{}, {make_throw(1, 300 * kMs, hit1), make_throw(2, 700 * kMs, hit2)}, epoch, sink,
                       config);
  ASSERT_TRUE(robot.start().has_value());
  EXPECT_FALSE(robot.start().has_value());  // only once

  sink.offer(make_target(hit1, epoch + 300 * kMs, monotonic_ns()));
  ASSERT_TRUE(wait_for([&] { return robot.throws_done() >= 1; }));
  sink.offer(make_target(hit2, epoch + 700 * kMs, monotonic_ns()));
  ASSERT_TRUE(wait_for([&] { return robot.all_throws_done(); }));
  robot.stop();
  robot.stop();  // idempotent

  EXPECT_TRUE(setup_ran.load());
  const auto outcomes = robot.outcomes();
  ASSERT_EQ(outcomes.size(), 2U);
  EXPECT_EQ(outcomes[0].throw_id, 1);
  EXPECT_EQ(outcomes[1].throw_id, 2);
  EXPECT_TRUE(outcomes[0].had_setpoint);
  EXPECT_TRUE(outcomes[1].had_setpoint);
  // Each target was offered hundreds of ms ahead; the board needs ~90-110 ms at 6 g.
  EXPECT_TRUE(outcomes[0].caught);
  EXPECT_TRUE(outcomes[1].caught);
  EXPECT_EQ(robot.catches(), 2);
  EXPECT_EQ(robot.setpoints_taken(), 2U);
  EXPECT_EQ(sink.counters().offered, 2U);
  EXPECT_EQ(sink.counters().replaced, 0U);
  EXPECT_LE(robot.board_position().norm(), RobotConfig{}.reach_m + 1e-9);
}

TEST(SimRobotThread, StopWithoutStartAndWithoutThrows) {
  InProcessSink sink;
  SimRobotThread idle(RobotConfig{}, {}, monotonic_ns(), sink);
  idle.stop();  // never started: nothing to join
  SimRobotThread robot(RobotConfig{}, {}, monotonic_ns(), sink);
  ASSERT_TRUE(robot.start().has_value());
  robot.stop();
  EXPECT_TRUE(robot.outcomes().empty());
  EXPECT_TRUE(robot.all_throws_done());
  EXPECT_EQ(robot.board_position(), Vector2d::Zero());
}

}  // namespace
