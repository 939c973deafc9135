// The robot simulator over CAN, against a scripted appliance (no kernel CAN needed): it starts on
// the scene clock, refuses another scene's clock, moves the board to setpoints received as CAN
// frames and catches the darts they point at, rejects corrupt setpoints, answers with robot
// status frames, and reports every throw.
#include <gtest/gtest.h>

#include <cmath>
#include <deque>
#include <mutex>
#include <thread>

#include "dartcatch/drivers/can/protocol.hpp"
#include "dartcatch/drivers/can/setpoint_codec.hpp"
#include "dartcatch/drivers/can/socketcan.hpp"
#include "dartcatch/tools/can_robot_sim.hpp"

namespace dartcatch::tools {
namespace {

using can::monotonic_now_ns;

// Plays the appliance: the scene clock every 100 ms, and for each throw (optionally) a setpoint
// aimed at its true impact point 250 ms before impact, plus one corrupt frame.
class ScriptedAppliance final : public can::CanPort {
 public:
  ScriptedAppliance(const RunConfig& config, std::vector<sim::Throw> throws, std::int64_t epoch_ns, bool aim,
                    std::uint8_t seed_low)
      : ids_(config.can.ids), throws_(std::move(throws)), epoch_(epoch_ns), aim_(aim), seed_low_(seed_low) {
    aimed_.assign(throws_.size(), false);
  }
  can::SendResult send(const can::CanFrame& f) noexcept override {
    if (f.id == ids_.robot_status) status_.push_back(f);
    return {can::SendStatus::sent, 0};
  }
  std::optional<can::Received> receive(can::ReceiveStatus* why) noexcept override {
    if (why != nullptr) *why = can::ReceiveStatus::empty;
    const std::int64_t now = monotonic_now_ns();
    can::Received r;
    r.rx_ns = now;
    if (now >= next_clock_) {
      next_clock_ = now + 100'000'000;
      can::SimClockFields c;
      c.scene_time_us = (now - epoch_) / 1000;
      c.seed_low = seed_low_;
      r.frame = can::encode_sim_clock(c, ids_.sim_clock);
      return r;
    }
    if (!corrupt_sent_) {
      corrupt_sent_ = true;
      r.frame = can::encode_setpoint(can::SetpointFields{}, ids_.setpoint);
      r.frame.data[5] ^= 0x40;
      return r;
    }
    for (std::size_t i = 0; aim_ && i < throws_.size(); ++i) {
      const std::int64_t impact = epoch_ + throws_[i].impact_ns;
      if (aimed_[i] || now < impact - 250'000'000 || now >= impact) continue;
      aimed_[i] = true;
      setpoint::Setpoint s;
      s.x_m = throws_[i].impact_xy.x();
      s.y_m = throws_[i].impact_xy.y();
      s.t_impact_ns = impact;
      s.track_id = static_cast<std::uint32_t>(i);
      r.frame = can::encode_setpoint(can::setpoint_fields(s, now, counter_++), ids_.setpoint);
      return r;
    }
    return std::nullopt;
  }
  std::optional<can::TxStamp> tx_stamp() noexcept override { return std::nullopt; }
  void wait(std::int64_t timeout_ns) noexcept override {
    if (timeout_ns > 0) std::this_thread::sleep_for(std::chrono::nanoseconds(timeout_ns));
  }
  const std::vector<can::CanFrame>& status() const { return status_; }

 private:
  can::ProtocolIds ids_;
  std::vector<sim::Throw> throws_;
  std::int64_t epoch_;
  bool aim_;
  std::uint8_t seed_low_;
  std::vector<bool> aimed_;
  std::int64_t next_clock_ = 0;
  bool corrupt_sent_ = false;
  std::uint8_t counter_ = 0;
  std::vector<can::CanFrame> status_;
};

RunConfig short_run() {
  RunConfig c;
  c.duration_s = 2.5;
  c.sim.scene.gap_between_throws_s = 0.3;
  c.sim.scene.seed = 7;
  return c;
}

CanRobotSimOptions options_for(const RunConfig& config) {
  CanRobotSimOptions o;
  o.config = config;
  o.wait_for_clock_ns = 2'000'000'000;
  o.linger_ns = 50'000'000;
  return o;
}

TEST(CanRobotSim, CatchesTheDartsItsSetpointsPointAtAndAnswersWithStatus) {
  const RunConfig config = short_run();
  const auto throws = live_cell_throws(config);
  ASSERT_GE(throws.size(), 2U);
  ScriptedAppliance appliance(config, throws, monotonic_now_ns() + 200'000'000, true, 7);
  auto report = run_can_robot_sim(appliance, options_for(config));
  ASSERT_TRUE(report.has_value()) << report.error().message;
  ASSERT_EQ(report->outcomes.size(), throws.size());
  EXPECT_EQ(report->catches(), static_cast<int>(throws.size())) << format_catch_report(*report);
  EXPECT_EQ(report->with_setpoint(), static_cast<int>(throws.size()));
  EXPECT_EQ(report->setpoints_received, throws.size());
  EXPECT_EQ(report->setpoints_rejected, 1U);
  EXPECT_EQ(report->setpoints_missing, 0U);
  // Status frames: decodable, and the last one counts the throws and catches.
  ASSERT_FALSE(appliance.status().empty());
  const auto last = can::decode_robot_status(appliance.status().back(), config.can.ids.robot_status);
  ASSERT_TRUE(last.has_value());
  EXPECT_EQ(last->catches, throws.size());
  EXPECT_EQ(last->throws, throws.size());
  bool rejected_flagged = false;
  for (const auto& f : appliance.status()) {
    const auto s = can::decode_robot_status(f, config.can.ids.robot_status);
    ASSERT_TRUE(s.has_value());
    rejected_flagged |= (s->flags & can::robot_flag::kSetpointRejected) != 0;
  }
  EXPECT_TRUE(rejected_flagged) << "the corrupt setpoint was not reported to the appliance";
  EXPECT_NE(format_catch_report(*report).find("catch report: "), std::string::npos);
}

TEST(CanRobotSim, WithoutSetpointsTheBoardStaysHome) {
  const RunConfig config = short_run();
  const auto throws = live_cell_throws(config);
  ScriptedAppliance appliance(config, throws, monotonic_now_ns() + 200'000'000, false, 7);
  auto report = run_can_robot_sim(appliance, options_for(config));
  ASSERT_TRUE(report.has_value()) << report.error().message;
  ASSERT_EQ(report->outcomes.size(), throws.size());
  EXPECT_EQ(report->with_setpoint(), 0);
  for (std::size_t i = 0; i < throws.size(); ++i) {
    const bool in_bull = throws[i].impact_xy.norm() <= config.robot.bull_radius_m;
    EXPECT_EQ(report->outcomes[i].caught, in_bull) << i;
  }
}

TEST(CanRobotSim, RefusesAnotherScenesClock) {
  const RunConfig config = short_run();
  ScriptedAppliance appliance(config, {}, monotonic_now_ns(), false, 8);
  auto report = run_can_robot_sim(appliance, options_for(config));
  ASSERT_FALSE(report.has_value());
  EXPECT_NE(report.error().message.find("same configuration"), std::string::npos) << report.error().message;
}

}  // namespace
}  // namespace dartcatch::tools
