#include "dartcatch/tools/can_robot_sim.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>

#include "dartcatch/drivers/can/e2e.hpp"
#include "dartcatch/drivers/can/protocol.hpp"
#include "dartcatch/drivers/can/setpoint_codec.hpp"
#include "dartcatch/drivers/can/socketcan.hpp"
#include "live_cell.hpp"

namespace dartcatch::tools {

namespace {

using can::monotonic_now_ns;

void say(const CanRobotSimOptions& o, const std::string& line) {
  if (o.say) o.say(line);
}

bool stopping(const CanRobotSimOptions& o) { return o.stop != nullptr && o.stop->load(); }

std::string outcome_line(const sim::ThrowOutcome& t) {
  char line[200];
  std::snprintf(line, sizeof line, "throw %d: %s, tip %.1f mm from the board centre, setpoint %s", t.throw_id,
                t.caught ? "CAUGHT" : "missed", t.miss_m * 1e3, t.had_setpoint ? "yes" : "no");
  return line;
}

// Waits for the appliance's scene clock; returns the host time of scene time 0.
Result<std::int64_t> wait_for_scene_clock(can::CanPort& port, const CanRobotSimOptions& o) {
  const can::ProtocolIds& ids = o.config.can.ids;
  const std::int64_t give_up = monotonic_now_ns() + o.wait_for_clock_ns;
  while (!stopping(o) && monotonic_now_ns() < give_up) {
    port.wait(10'000'000);
    while (auto r = port.receive()) {
      if (r->is_error || r->frame.id != ids.sim_clock) continue;
      const auto clock = can::decode_sim_clock(r->frame, ids.sim_clock);
      if (!clock) {
        say(o, "rejected: " + can::describe(clock.error()));
        continue;
      }
      const auto seed_low = static_cast<std::uint8_t>(o.config.sim.scene.seed & 0xFF);
      if (clock->seed_low != seed_low) {
        return fail("the appliance simulates a scene whose seed's low byte is " + std::to_string(clock->seed_low) +
                    ", this robot simulator's seed is " + std::to_string(o.config.sim.scene.seed) +
                    ": give both the same configuration");
      }
      return r->rx_ns - clock->scene_time_us * 1000;
    }
  }
  if (stopping(o)) return fail("stopped before the appliance's scene clock arrived");
  return fail("no scene clock (id " + std::to_string(ids.sim_clock) + ") from the appliance within " +
              std::to_string(o.wait_for_clock_ns / 1'000'000'000) +
              " s: is `dartcatch run` running with cameras: sim and setpoints: can on this bus?");
}

can::RobotState state_of(const sim::SimulatedRobot& robot, bool have_target) {
  if (robot.board_velocity().norm() > 1e-3) return can::RobotState::moving;
  return have_target ? can::RobotState::holding : can::RobotState::idle;
}

}  // namespace

int CanRobotSimReport::catches() const {
  int n = 0;
  for (const auto& o : outcomes) n += o.caught ? 1 : 0;
  return n;
}

int CanRobotSimReport::with_setpoint() const {
  int n = 0;
  for (const auto& o : outcomes) n += o.had_setpoint ? 1 : 0;
  return n;
}

std::string format_catch_report(const CanRobotSimReport& r) {
  char line[400];
  std::snprintf(line, sizeof line,
                "catch report: %zu throws, %d caught, %d with a setpoint before impact (%d scheduled); setpoints: "
                "%llu received, %llu rejected, %llu missing by the alive counter; %llu heartbeats; %llu status sent; "
                "%llu frames dropped by the kernel (receive queue full)",
                r.outcomes.size(), r.catches(), r.with_setpoint(), r.throws_scheduled,
                static_cast<unsigned long long>(r.setpoints_received), static_cast<unsigned long long>(r.setpoints_rejected),
                static_cast<unsigned long long>(r.setpoints_missing), static_cast<unsigned long long>(r.heartbeats),
                static_cast<unsigned long long>(r.status_sent), static_cast<unsigned long long>(r.kernel_drops));
  return line;
}

Result<CanRobotSimReport> run_can_robot_sim(can::CanPort& port, const CanRobotSimOptions& o) {
  const can::ProtocolIds& ids = o.config.can.ids;
  auto epoch = wait_for_scene_clock(port, o);
  if (!epoch) return std::unexpected(epoch.error());
  const std::vector<sim::Throw> throws = live_cell_throws(o.config);
  std::int64_t last_impact = *epoch;
  for (const sim::Throw& t : throws) last_impact = std::max(last_impact, *epoch + t.impact_ns);
  CanRobotSimReport report;
  report.throws_scheduled = static_cast<int>(throws.size());
  say(o, "scene clock received; " + std::to_string(throws.size()) + " throws scheduled, seed " +
             std::to_string(o.config.sim.scene.seed));

  sim::SimulatedRobot robot(o.config.robot, throws, *epoch);
  can::AliveCounterCheck counter_check;
  std::optional<can::TrackerState> appliance_state;
  std::uint8_t ack = 0, flags = 0, status_counter = 0;
  bool have_target = false;
  std::int64_t last_target_impact = 0;
  const auto status_period = static_cast<std::int64_t>(std::llround(1e9 / o.config.can.robot_status_hz));
  std::int64_t next_status = monotonic_now_ns();
  std::size_t reported = 0;
  const bool open_ended = o.config.duration_s <= 0.0;

  for (;;) {
    const std::int64_t now = monotonic_now_ns();
    // Whatever arrived is read before deciding to stop, so every frame sent is counted.
    const bool last_round = stopping(o) || (!open_ended && reported == throws.size() && now > last_impact + o.linger_ns);

    std::optional<setpoint::Setpoint> target;
    while (auto r = port.receive()) {
      report.kernel_drops = std::max<std::uint64_t>(report.kernel_drops, r->dropped_before);
      if (r->is_error) continue;
      if (r->frame.id == ids.setpoint) {
        const auto f = can::decode_setpoint(r->frame, ids.setpoint);
        if (!f) {
          ++report.setpoints_rejected;
          flags |= can::robot_flag::kSetpointRejected;
          say(o, "setpoint rejected: " + can::describe(f.error()));
          continue;
        }
        int lost = 0;
        const can::CounterVerdict verdict = counter_check.check(f->counter, &lost);
        if (verdict == can::CounterVerdict::skipped) {
          report.setpoints_missing += static_cast<std::uint64_t>(lost);
          flags |= can::robot_flag::kSetpointSkipped;
          say(o, "setpoint alive counter " + std::to_string(f->counter) + ": " + std::to_string(lost) +
                     " setpoint(s) missing before it");
        } else if (verdict == can::CounterVerdict::repeated) {
          say(o, "setpoint alive counter " + std::to_string(f->counter) + " repeated");
        }
        ++report.setpoints_received;
        ack = f->counter;
        target = can::setpoint_from_fields(*f, r->rx_ns);
        if (std::hypot(target->x_m, target->y_m) > o.config.robot.reach_m) flags |= can::robot_flag::kTargetLimited;
        have_target = true;
        last_target_impact = target->t_impact_ns;
      } else if (r->frame.id == ids.heartbeat) {
        const auto h = can::decode_heartbeat(r->frame, ids.heartbeat);
        if (!h) continue;
        ++report.heartbeats;
        if (!appliance_state || *appliance_state != h->state) {
          appliance_state = h->state;
          say(o, std::string("appliance heartbeat: ") + can::tracker_state_name(h->state) + ", faults 0x" + [&] {
            char b[8];
            std::snprintf(b, sizeof b, "%02X", static_cast<unsigned>(h->faults));
            return std::string(b);
          }());
        }
      }
    }
    if (last_round) break;
    robot.advance(now, target);
    while (reported < robot.outcomes().size()) say(o, outcome_line(robot.outcomes()[reported++]));
    if (have_target && now > last_target_impact + o.config.robot.return_after_ns) have_target = false;

    if (now >= next_status) {
      can::RobotStatusFields s;
      s.counter = status_counter;
      s.state = state_of(robot, have_target);
      s.board_x_mm = robot.board_position().x() * 1e3;
      s.board_y_mm = robot.board_position().y() * 1e3;
      s.setpoint_counter = ack;
      s.flags = flags;
      s.throws = static_cast<std::uint8_t>(robot.outcomes().size() & 63U);
      s.catches = static_cast<std::uint8_t>(static_cast<unsigned>(robot.catches()) & 63U);
      if (port.send(can::encode_robot_status(s, ids.robot_status)).status == can::SendStatus::sent) {
        status_counter = static_cast<std::uint8_t>((status_counter + 1) & 0x0F);
        ++report.status_sent;
        flags = 0;  // reported
      }
      next_status += status_period;
      if (next_status <= now) next_status = now + status_period;
    }
    const std::int64_t next_tick = now + o.period_ns;
    port.wait(std::min(next_tick, next_status) - monotonic_now_ns());
  }
  report.outcomes = robot.outcomes();
  return report;
}

}  // namespace dartcatch::tools
