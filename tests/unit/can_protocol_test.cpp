// The CAN protocol's encoders and decoders: values round-trip within half a step, every field's
// limits are exact, values out of range are clamped to the nearest end and flagged (never
// wrapped), malformed frames are rejected with a message naming what is wrong, and the DBC
// file decodes the encoder's frames to the decoder's values.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>

#include "dartcatch/drivers/can/e2e.hpp"
#include "dartcatch/drivers/can/protocol.hpp"
#include "dartcatch/drivers/can/setpoint_codec.hpp"
#include "dbc_reader.hpp"
#include "source_tree.hpp"

namespace {

using namespace dartcatch::can;

constexpr std::uint32_t kSetpointId = 0x120;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

SetpointFields decoded_setpoint(const SetpointFields& in, bool fd = false) {
  const auto out = decode_setpoint(encode_setpoint(in, kSetpointId, fd), kSetpointId);
  EXPECT_TRUE(out.has_value()) << (out ? "" : describe(out.error()));
  return out.value_or(SetpointFields{});
}

// The source tree, from this file's place in it (tests/unit/).
std::string source(const std::string& relative) {
  return (dartcatch::test::source_root() / relative).string();
}

TEST(CanCrc, StandardCheckValue) {
  const std::uint8_t check[] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  EXPECT_EQ(crc8_sae_j1850(check), 0x4B);
}

TEST(CanCrc, IdentifierIsPartOfTheCrc) {
  const std::uint8_t payload[] = {1, 2, 3, 4, 5, 6, 7};
  EXPECT_NE(e2e_crc8(0x120, payload), e2e_crc8(0x121, payload));
}

TEST(CanAliveCounter, NextRepeatedSkippedAndWrap) {
  AliveCounterCheck check;
  int lost = -1;
  EXPECT_EQ(check.check(14, &lost), CounterVerdict::first);
  EXPECT_EQ(check.check(15, &lost), CounterVerdict::next);
  EXPECT_EQ(check.check(0, &lost), CounterVerdict::next);  // wraps 15 -> 0
  EXPECT_EQ(check.check(0, &lost), CounterVerdict::repeated);
  EXPECT_EQ(check.check(3, &lost), CounterVerdict::skipped);
  EXPECT_EQ(lost, 2);
}

TEST(CanSetpoint, RoundTripWithinHalfAStep) {
  SetpointFields in;
  in.x_mm = 123.456;
  in.y_mm = -87.66;
  in.time_to_impact_ms = 312.6;
  in.sigma_mm = 4.3;
  in.track = 9;
  in.counter = 13;
  const SetpointFields out = decoded_setpoint(in);
  EXPECT_NEAR(out.x_mm, in.x_mm, 0.05);
  EXPECT_NEAR(out.y_mm, in.y_mm, 0.05);
  EXPECT_NEAR(out.time_to_impact_ms, in.time_to_impact_ms, 0.125);
  EXPECT_NEAR(out.sigma_mm, in.sigma_mm, 0.25);
  EXPECT_EQ(out.track, 9);
  EXPECT_EQ(out.counter, 13);
  EXPECT_FALSE(out.position_clamped);
  EXPECT_FALSE(out.timing_clamped);
  EXPECT_FALSE(out.extended);
}

TEST(CanSetpoint, PositionLimitsAreExactAndBeyondIsClampedAndFlagged) {
  for (const double limit : {819.1, -819.1}) {
    SetpointFields in;
    in.x_mm = limit;
    in.y_mm = limit;
    SetpointFields out = decoded_setpoint(in);
    EXPECT_DOUBLE_EQ(out.x_mm, limit);
    EXPECT_DOUBLE_EQ(out.y_mm, limit);
    EXPECT_FALSE(out.position_clamped) << limit;
    for (const double beyond : {limit * 1.0001, limit * 2.0, limit * 1e9}) {
      in.x_mm = beyond;
      in.y_mm = 0.0;
      out = decoded_setpoint(in);
      EXPECT_DOUBLE_EQ(out.x_mm, limit) << beyond;  // nearest end, never wrapped to the other sign
      EXPECT_TRUE(out.position_clamped) << beyond;
      EXPECT_FALSE(out.timing_clamped);
      in.x_mm = 0.0;
      in.y_mm = beyond;
      out = decoded_setpoint(in);
      EXPECT_DOUBLE_EQ(out.y_mm, limit) << beyond;
      EXPECT_TRUE(out.position_clamped) << beyond;
    }
  }
  SetpointFields nan;
  nan.x_mm = kNaN;
  const SetpointFields out = decoded_setpoint(nan);
  EXPECT_DOUBLE_EQ(out.x_mm, 0.0);
  EXPECT_TRUE(out.position_clamped);
}

TEST(CanSetpoint, TimeAndSigmaLimits) {
  SetpointFields in;
  in.time_to_impact_ms = 1023.75;
  in.sigma_mm = 31.5;
  SetpointFields out = decoded_setpoint(in);
  EXPECT_DOUBLE_EQ(out.time_to_impact_ms, 1023.75);
  EXPECT_DOUBLE_EQ(out.sigma_mm, 31.5);
  EXPECT_FALSE(out.timing_clamped);

  in.time_to_impact_ms = 0.0;
  in.sigma_mm = 0.0;
  out = decoded_setpoint(in);
  EXPECT_DOUBLE_EQ(out.time_to_impact_ms, 0.0);
  EXPECT_FALSE(out.timing_clamped);

  in.time_to_impact_ms = -5.0;  // the impact is already past: 0, flagged
  out = decoded_setpoint(in);
  EXPECT_DOUBLE_EQ(out.time_to_impact_ms, 0.0);
  EXPECT_TRUE(out.timing_clamped);
  EXPECT_FALSE(out.position_clamped);

  in.time_to_impact_ms = 5000.0;
  out = decoded_setpoint(in);
  EXPECT_DOUBLE_EQ(out.time_to_impact_ms, 1023.75);
  EXPECT_TRUE(out.timing_clamped);

  in.time_to_impact_ms = 10.0;
  in.sigma_mm = 100.0;
  out = decoded_setpoint(in);
  EXPECT_DOUBLE_EQ(out.sigma_mm, 31.5);
  EXPECT_TRUE(out.timing_clamped);

  in.sigma_mm = kNaN;
  out = decoded_setpoint(in);
  EXPECT_DOUBLE_EQ(out.sigma_mm, 0.0);
  EXPECT_TRUE(out.timing_clamped);
}

TEST(CanSetpoint, TrackAndCounterAreFourBitIdentifiers) {
  SetpointFields in;
  in.track = 15;
  in.counter = 15;
  SetpointFields out = decoded_setpoint(in);
  EXPECT_EQ(out.track, 15);
  EXPECT_EQ(out.counter, 15);
  in.track = 0;
  in.counter = 0;
  out = decoded_setpoint(in);
  EXPECT_EQ(out.track, 0);
  EXPECT_EQ(out.counter, 0);
}

TEST(CanSetpoint, FdFrameCarriesTheExtension) {
  SetpointFields in;
  in.x_mm = 10.0;
  in.trigger_sequence = 0xDEADBEEF;
  in.track_id = 65535;
  in.sequence = 4242;
  const CanFrame f = encode_setpoint(in, kSetpointId, true);
  EXPECT_TRUE(f.fd);
  EXPECT_EQ(f.len, 16);
  const auto out = decode_setpoint(f, kSetpointId);
  ASSERT_TRUE(out.has_value());
  EXPECT_TRUE(out->extended);
  EXPECT_EQ(out->trigger_sequence, 0xDEADBEEFU);
  EXPECT_EQ(out->track_id, 65535);
  EXPECT_EQ(out->sequence, 4242);
  EXPECT_DOUBLE_EQ(out->x_mm, 10.0);
}

TEST(CanSetpoint, RejectsWrongIdLengthFormatCrcAndReservedRaw) {
  const CanFrame good = encode_setpoint(SetpointFields{}, kSetpointId);
  auto e = decode_setpoint(good, 0x121);
  ASSERT_FALSE(e.has_value());
  EXPECT_EQ(e.error().problem, DecodeProblem::wrong_id);

  CanFrame shorter = good;
  shorter.len = 7;
  e = decode_setpoint(shorter, kSetpointId);
  ASSERT_FALSE(e.has_value());
  EXPECT_EQ(e.error().problem, DecodeProblem::wrong_length);
  EXPECT_NE(describe(e.error()).find("0x120"), std::string::npos);
  EXPECT_NE(describe(e.error()).find("length 7"), std::string::npos);

  CanFrame fd_wrong = good;
  fd_wrong.fd = true;
  e = decode_setpoint(fd_wrong, kSetpointId);
  ASSERT_FALSE(e.has_value());
  EXPECT_EQ(e.error().problem, DecodeProblem::wrong_length);

  // Every single-bit error in the payload is caught by the CRC.
  for (int bit = 0; bit < 64; ++bit) {
    CanFrame flipped = good;
    flipped.data[static_cast<std::size_t>(bit / 8)] ^= static_cast<std::uint8_t>(1U << (bit % 8));
    e = decode_setpoint(flipped, kSetpointId);
    ASSERT_FALSE(e.has_value()) << bit;
    EXPECT_EQ(e.error().problem, DecodeProblem::bad_crc) << bit;
  }

  // x raw -8192 is never sent: a frame with it (and a valid CRC) is rejected, naming the field.
  CanFrame reserved = good;
  reserved.data[2] = 0x00;
  reserved.data[3] = 0x20;  // bits 16..29 = 0x2000 = -8192 in 14-bit two's complement
  reserved.data[0] = e2e_crc8(reserved.id, {reserved.data.data() + 1, 7});
  e = decode_setpoint(reserved, kSetpointId);
  ASSERT_FALSE(e.has_value());
  EXPECT_EQ(e.error().problem, DecodeProblem::raw_out_of_range);
  EXPECT_NE(describe(e.error()).find("field x"), std::string::npos) << describe(e.error());
}

TEST(CanHeartbeat, RoundTripAndLimits) {
  HeartbeatFields in;
  in.counter = 7;
  in.state = TrackerState::fault;
  in.faults = fault::kKnown;
  in.setpoints_sent = 65535;
  in.setpoints_lost = 4095;
  in.bus_errors = 4095;
  const auto out = decode_heartbeat(encode_heartbeat(in, 0x121), 0x121);
  ASSERT_TRUE(out.has_value());
  EXPECT_EQ(out->counter, 7);
  EXPECT_EQ(out->state, TrackerState::fault);
  EXPECT_EQ(out->faults, fault::kKnown);
  EXPECT_EQ(out->setpoints_sent, 65535);
  EXPECT_EQ(out->setpoints_lost, 4095);
  EXPECT_EQ(out->bus_errors, 4095);

  CanFrame bad_state = encode_heartbeat(in, 0x121);
  bad_state.data[1] = static_cast<std::uint8_t>((bad_state.data[1] & 0x0F) | 0x50);  // state 5
  bad_state.data[0] = e2e_crc8(0x121, {bad_state.data.data() + 1, 7});
  const auto e = decode_heartbeat(bad_state, 0x121);
  ASSERT_FALSE(e.has_value());
  EXPECT_NE(describe(e.error()).find("state"), std::string::npos);
}

TEST(CanRobotStatus, RoundTripAndClampedBoard) {
  RobotStatusFields in;
  in.counter = 3;
  in.state = RobotState::holding;
  in.board_x_mm = -250.3;
  in.board_y_mm = 5000.0;  // clamped to 819.1
  in.setpoint_counter = 12;
  in.flags = robot_flag::kSetpointSkipped | robot_flag::kTargetLimited;
  in.throws = 63;
  in.catches = 62;
  const auto out = decode_robot_status(encode_robot_status(in, 0x140), 0x140);
  ASSERT_TRUE(out.has_value());
  EXPECT_EQ(out->state, RobotState::holding);
  EXPECT_NEAR(out->board_x_mm, -250.3, 0.05);
  EXPECT_DOUBLE_EQ(out->board_y_mm, 819.1);
  EXPECT_EQ(out->setpoint_counter, 12);
  EXPECT_EQ(out->flags, in.flags);
  EXPECT_EQ(out->throws, 63);
  EXPECT_EQ(out->catches, 62);
}

TEST(CanSimClock, RoundTripAndLimits) {
  for (const std::int64_t t : {std::int64_t{0}, std::int64_t{-1'500'000}, std::int64_t{3'600'000'000},
                               scale::kSceneTimeRawMax, -scale::kSceneTimeRawMax}) {
    SimClockFields in;
    in.scene_time_us = t;
    in.seed_low = 0xA5;
    const auto out = decode_sim_clock(encode_sim_clock(in, 0x1F0), 0x1F0);
    ASSERT_TRUE(out.has_value());
    EXPECT_EQ(out->scene_time_us, t);
    EXPECT_EQ(out->seed_low, 0xA5);
  }
  SimClockFields huge;
  huge.scene_time_us = std::numeric_limits<std::int64_t>::max();
  const auto out = decode_sim_clock(encode_sim_clock(huge, 0x1F0), 0x1F0);
  ASSERT_TRUE(out.has_value());
  EXPECT_EQ(out->scene_time_us, scale::kSceneTimeRawMax);  // clamped, not wrapped
}

TEST(CanSetpointCodec, FromTrackerSetpointAndBack) {
  dartcatch::setpoint::Setpoint s;
  s.x_m = 0.1234;
  s.y_m = -0.05;
  s.t_impact_ns = 1'000'000'000 + 250'000'000;
  s.cov_xx = 4e-6;  // 2 mm sigma
  s.cov_yy = 1e-6;
  s.track_id = 35;
  const SetpointFields f = setpoint_fields(s, 1'000'000'000, 5);
  EXPECT_NEAR(f.x_mm, 123.4, 1e-9);
  EXPECT_NEAR(f.time_to_impact_ms, 250.0, 1e-9);
  EXPECT_NEAR(f.sigma_mm, 2.0, 1e-9);
  EXPECT_EQ(f.track, 35 % 16);
  const auto decoded = decode_setpoint(encode_setpoint(f, kSetpointId), kSetpointId);
  ASSERT_TRUE(decoded.has_value());
  const auto back = setpoint_from_fields(*decoded, 2'000'000'000);
  EXPECT_EQ(back.t_impact_ns, 2'250'000'000);
  EXPECT_NEAR(back.x_m, 0.1234, 5e-5);
  EXPECT_NEAR(back.cov_xx, 4e-6, 1e-7);
}

TEST(CanSetpointCodec, SigmaIsTheLargerEigenvalueRoot) {
  EXPECT_NEAR(sigma_radius_m(1.0, 0.0, 4.0), 2.0, 1e-12);
  EXPECT_NEAR(sigma_radius_m(2.0, 1.0, 2.0), std::sqrt(3.0), 1e-12);
  EXPECT_EQ(sigma_radius_m(0.0, 0.0, 0.0), 0.0);
}

// The DBC file and the code describe the same layout: decode the encoder's frames with a reader
// of deploy/dartcatch.dbc and compare with the decoder's values, and the DBC's ranges with the
// encoder's clamped extremes.
TEST(CanDbc, DecodesTheEncodersFramesToTheDecodersValues) {
  const dbc::Database db = dbc::read(source("deploy/dartcatch.dbc"));
  ASSERT_TRUE(db.error.empty()) << db.error;
  const dbc::Message* m = db.by_name("Setpoint");
  ASSERT_NE(m, nullptr);
  EXPECT_EQ(m->id, 0x120U);
  EXPECT_EQ(m->dlc, 8);
  for (const double x : {-819.1, -1.2, 0.0, 0.1, 555.5, 819.1, 2000.0}) {
    SetpointFields in;
    in.x_mm = x;
    in.y_mm = -x / 2;
    in.time_to_impact_ms = 100.25 + x;
    in.sigma_mm = std::fabs(x) / 30;
    in.track = 11;
    in.counter = 6;
    const CanFrame f = encode_setpoint(in, 0x120);
    const SetpointFields out = decode_setpoint(f, 0x120).value();
    const auto v = [&](const char* name) { return dbc::decode(*m->signal(name), f.data.data(), f.len).value(); };
    EXPECT_NEAR(v("X"), out.x_mm, 1e-9);
    EXPECT_NEAR(v("Y"), out.y_mm, 1e-9);
    EXPECT_NEAR(v("TimeToImpact"), out.time_to_impact_ms, 1e-9);
    EXPECT_NEAR(v("Sigma"), out.sigma_mm, 1e-9);
    EXPECT_EQ(v("TrackId"), out.track);
    EXPECT_EQ(v("AliveCounter"), out.counter);
    EXPECT_EQ(v("PositionClamped"), out.position_clamped ? 1 : 0);
    EXPECT_EQ(v("TimingClamped"), out.timing_clamped ? 1 : 0);
    EXPECT_EQ(v("Crc"), f.data[0]);
  }
  SetpointFields extreme;
  extreme.x_mm = 1e9;
  extreme.y_mm = -1e9;
  extreme.time_to_impact_ms = 1e9;
  extreme.sigma_mm = 1e9;
  const CanFrame f = encode_setpoint(extreme, 0x120);
  EXPECT_NEAR(dbc::decode(*m->signal("X"), f.data.data(), 8).value(), m->signal("X")->maximum, 1e-9);
  EXPECT_NEAR(dbc::decode(*m->signal("Y"), f.data.data(), 8).value(), m->signal("Y")->minimum, 1e-9);
  EXPECT_NEAR(dbc::decode(*m->signal("TimeToImpact"), f.data.data(), 8).value(), m->signal("TimeToImpact")->maximum, 1e-9);
  EXPECT_NEAR(dbc::decode(*m->signal("Sigma"), f.data.data(), 8).value(), m->signal("Sigma")->maximum, 1e-9);
}

TEST(CanDbc, OtherMessagesMatchToo) {
  const dbc::Database db = dbc::read(source("deploy/dartcatch.dbc"));
  ASSERT_TRUE(db.error.empty()) << db.error;
  const dbc::Message* hb = db.by_name("Heartbeat");
  const dbc::Message* rs = db.by_name("RobotStatus");
  const dbc::Message* sc = db.by_name("SimClock");
  ASSERT_TRUE(hb && rs && sc);
  ProtocolIds ids;
  EXPECT_EQ(hb->id, ids.heartbeat);
  EXPECT_EQ(rs->id, ids.robot_status);
  EXPECT_EQ(sc->id, ids.sim_clock);

  HeartbeatFields h;
  h.counter = 9;
  h.state = TrackerState::tracking;
  h.faults = fault::kRobotSilent | fault::kTxOverrun;
  h.setpoints_sent = 54321;
  h.setpoints_lost = 1234;
  h.bus_errors = 77;
  CanFrame f = encode_heartbeat(h, ids.heartbeat);
  const auto hv = [&](const char* n) { return dbc::decode(*hb->signal(n), f.data.data(), 8).value(); };
  EXPECT_EQ(hv("AliveCounter"), 9);
  EXPECT_EQ(hv("State"), 2);
  EXPECT_EQ(hv("Faults"), h.faults);
  EXPECT_EQ(hv("SetpointsSent"), 54321);
  EXPECT_EQ(hv("SetpointsLost"), 1234);
  EXPECT_EQ(hv("BusErrors"), 77);

  RobotStatusFields r;
  r.state = RobotState::moving;
  r.board_x_mm = -12.3;
  r.board_y_mm = 45.6;
  r.setpoint_counter = 14;
  r.flags = robot_flag::kSetpointRejected;
  r.throws = 40;
  r.catches = 33;
  f = encode_robot_status(r, ids.robot_status);
  const auto rv = [&](const char* n) { return dbc::decode(*rs->signal(n), f.data.data(), 8).value(); };
  EXPECT_EQ(rv("State"), 1);
  EXPECT_NEAR(rv("BoardX"), -12.3, 1e-9);
  EXPECT_NEAR(rv("BoardY"), 45.6, 1e-9);
  EXPECT_EQ(rv("SetpointAck"), 14);
  EXPECT_EQ(rv("Flags"), 1);
  EXPECT_EQ(rv("Throws"), 40);
  EXPECT_EQ(rv("Catches"), 33);

  SimClockFields s;
  s.scene_time_us = -1'234'567;
  s.seed_low = 200;
  f = encode_sim_clock(s, ids.sim_clock);
  EXPECT_EQ(dbc::decode(*sc->signal("SceneTime"), f.data.data(), 8).value(), -1'234'567.0);
  EXPECT_EQ(dbc::decode(*sc->signal("SeedLow"), f.data.data(), 8).value(), 200.0);
}

TEST(CanDbc, ReadsCandumpLines) {
  const auto a = dbc::parse_candump_line("(1734320000.123456) vcan0 120#11223344556677FF");
  ASSERT_TRUE(a.has_value());
  EXPECT_EQ(a->id, 0x120U);
  ASSERT_EQ(a->data.size(), 8U);
  EXPECT_EQ(a->data[7], 0xFF);
  const auto b = dbc::parse_candump_line("  vcan0  120   [8]  11 22 33 44 55 66 77 FF");
  ASSERT_TRUE(b.has_value());
  EXPECT_EQ(b->data, a->data);
}

}  // namespace
