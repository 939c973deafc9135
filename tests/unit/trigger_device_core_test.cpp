// The device side of the USB trigger protocol (firmware_host/protocol/device_core): what the
// firmware and the gadget emulator do on each request and each tick.
#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <cstring>
#include <vector>

#include "dartcatch/firmware_host/protocol/device_core.hpp"

namespace {

using namespace dartcatch::firmware_host::protocol;
using Bytes = std::vector<std::uint8_t>;

DeviceIdentity identity(std::uint8_t outputs = 4) {
  DeviceIdentity id;
  id.outputs = outputs;
  std::strncpy(id.firmware.data(), "core-test", id.firmware.size() - 1);
  return id;
}

SetupPacket out_setup(Request r, std::size_t length) {
  return SetupPacket{kRequestTypeOut, static_cast<std::uint8_t>(r), 0, 0, static_cast<std::uint16_t>(length)};
}
SetupPacket in_setup(Request r, std::size_t length, std::uint16_t value = 0) {
  return SetupPacket{kRequestTypeIn, static_cast<std::uint8_t>(r), value, 0, static_cast<std::uint16_t>(length)};
}

template <typename M>
Bytes encoded(const M& m) {
  Bytes b(kMaxMessageSize);
  b.resize(encode(m, Out(b)));
  return b;
}

// One OUT request as the USB stack delivers it: SETUP, then the data stage.
SetupAction send(DeviceCore& core, Request r, const Bytes& data, std::int64_t now = 0) {
  const SetupPacket s = out_setup(r, data.size());
  std::array<std::uint8_t, kMaxMessageSize> reply{};
  const SetupResult result = core.on_setup(s, now, Out(reply));
  if (result.action == SetupAction::read_data) core.on_data(s, In(data), now);
  return result.action;
}

StatusReply status_of(DeviceCore& core) {
  std::array<std::uint8_t, kMaxMessageSize> reply{};
  const SetupResult r = core.on_setup(in_setup(Request::get_status, kStatusReplySize), 0, Out(reply));
  EXPECT_EQ(r.action, SetupAction::reply);
  StatusReply s;
  EXPECT_EQ(decode(In(reply.data(), r.reply_size), s), ProtocolError::ok);
  return s;
}

Configure configure(std::uint64_t period_ns, std::uint64_t count = 0, std::uint8_t mask = 1) {
  Configure c;
  c.period_ns = period_ns;
  c.pulse_width_ns = 100;
  c.enable_mask = mask;
  c.count = count;
  return c;
}

std::vector<EventRecord> drain(DeviceCore& core) {
  std::vector<EventRecord> out;
  std::array<std::uint8_t, 512> buf{};
  for (;;) {
    const std::size_t n = core.take_records(Out(buf));
    if (n == 0) break;
    EXPECT_EQ(n % kEventRecordSize, 0u);
    for (std::size_t at = 0; at < n; at += kEventRecordSize) {
      EventRecord r;
      EXPECT_EQ(decode(In(buf.data() + at, kEventRecordSize), r), ProtocolError::ok);
      out.push_back(r);
    }
  }
  return out;
}

TEST(TriggerDeviceCore, AnswersVersionAndPing) {
  DeviceCore core(identity(2));
  std::array<std::uint8_t, kMaxMessageSize> reply{};
  SetupResult r = core.on_setup(in_setup(Request::get_version, kVersionReplySize), 0, Out(reply));
  ASSERT_EQ(r.action, SetupAction::reply);
  VersionReply v;
  ASSERT_EQ(decode(In(reply.data(), r.reply_size), v), ProtocolError::ok);
  EXPECT_EQ(v.protocol_version, kProtocolVersion);
  EXPECT_EQ(v.outputs, 2);
  EXPECT_STREQ(v.firmware.data(), "core-test");

  r = core.on_setup(in_setup(Request::ping, kPingReplySize, 0x1234), 5'000'000'123, Out(reply));
  ASSERT_EQ(r.action, SetupAction::reply);
  PingReply p;
  ASSERT_EQ(decode(In(reply.data(), r.reply_size), p), ProtocolError::ok);
  EXPECT_EQ(p.ping_id, 0x1234);
  EXPECT_EQ(p.device_ns, 5'000'000'123);
}

TEST(TriggerDeviceCore, ConfiguredStartMakesPulsesOnePeriodApart) {
  DeviceCore core(identity());
  ASSERT_EQ(send(core, Request::configure, encoded(configure(2'000'000))), SetupAction::read_data);
  EXPECT_EQ(core.state(), DeviceState::configured);
  ASSERT_EQ(send(core, Request::start, encoded(Start{77}), 1'000'000'000), SetupAction::read_data);
  EXPECT_EQ(core.state(), DeviceState::running);
  EXPECT_EQ(core.next_pulse_ns(), 1'002'000'000);
  core.tick(1'001'999'999);
  EXPECT_EQ(core.queued(), 0u);
  core.tick(1'010'000'000);  // late: catches up on every pulse due
  const std::vector<EventRecord> events = drain(core);
  ASSERT_EQ(events.size(), 5u);
  for (std::size_t i = 0; i < events.size(); ++i) {
    EXPECT_EQ(events[i].sequence, i);
    EXPECT_EQ(events[i].session, 77u);
    EXPECT_EQ(events[i].device_ns, 1'002'000'000 + 2'000'000 * static_cast<std::int64_t>(i));
    EXPECT_EQ(events[i].flags, 0);
  }
  const StatusReply s = status_of(core);
  EXPECT_EQ(s.state, DeviceState::running);
  EXPECT_EQ(s.events_made, 5u);
  EXPECT_EQ(s.next_sequence, 5u);
  EXPECT_EQ(s.last_result, ProtocolError::ok);
  EXPECT_EQ(s.command_count, 2u);

  ASSERT_EQ(send(core, Request::stop, encoded(Stop{})), SetupAction::read_data);
  EXPECT_EQ(core.state(), DeviceState::configured);
  core.tick(2'000'000'000);
  EXPECT_EQ(core.queued(), 0u);
}

TEST(TriggerDeviceCore, CountReachedFlagsTheLastEventAndStops) {
  DeviceCore core(identity());
  send(core, Request::configure, encoded(configure(1'000'000, 3)));
  send(core, Request::start, encoded(Start{1}), 0);
  core.tick(100'000'000);
  const std::vector<EventRecord> events = drain(core);
  ASSERT_EQ(events.size(), 3u);
  EXPECT_EQ(events[2].flags, kEventLast);
  EXPECT_EQ(core.state(), DeviceState::configured);
}

TEST(TriggerDeviceCore, AFullQueueDropsAndFlagsTheNextRecord) {
  DeviceCore core(identity());
  send(core, Request::configure, encoded(configure(100'000)));  // the identity's 10 kHz maximum
  send(core, Request::start, encoded(Start{1}), 0);
  const std::int64_t overrun = 10;
  core.tick(static_cast<std::int64_t>(DeviceCore::kQueueCapacity + overrun) * 100'000);
  EXPECT_EQ(core.queued(), DeviceCore::kQueueCapacity);
  EXPECT_EQ(status_of(core).events_dropped, static_cast<std::uint64_t>(overrun));
  std::vector<EventRecord> events = drain(core);
  ASSERT_EQ(events.size(), DeviceCore::kQueueCapacity);
  EXPECT_EQ(events.back().sequence, DeviceCore::kQueueCapacity - 1);
  core.tick(static_cast<std::int64_t>(DeviceCore::kQueueCapacity + overrun + 1) * 100'000);
  events = drain(core);
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].sequence, DeviceCore::kQueueCapacity + overrun);
  EXPECT_EQ(events[0].flags, kEventOverflow);
  EXPECT_EQ(events[0].dropped_before, overrun);
}

TEST(TriggerDeviceCore, TakeRecordsWritesWholeRecordsOnly) {
  DeviceCore core(identity());
  send(core, Request::configure, encoded(configure(100'000)));
  send(core, Request::start, encoded(Start{1}), 0);
  core.tick(300'000);
  std::array<std::uint8_t, 2 * kEventRecordSize + 10> buf{};
  EXPECT_EQ(core.take_records(Out(buf)), 2 * kEventRecordSize);
  EXPECT_EQ(core.queued(), 1u);
}

TEST(TriggerDeviceCore, RefusedRequestsLeaveTheirReasonInTheStatus) {
  DeviceCore core(identity(1));
  std::array<std::uint8_t, kMaxMessageSize> reply{};

  EXPECT_EQ(send(core, Request::start, encoded(Start{1})), SetupAction::read_data);
  EXPECT_EQ(status_of(core).last_result, ProtocolError::not_configured);
  EXPECT_EQ(core.state(), DeviceState::idle);

  SetupPacket unknown{kRequestTypeOut, 0x7E, 0, 0, 0};
  EXPECT_EQ(core.on_setup(unknown, 0, Out(reply)).action, SetupAction::stall);
  StatusReply s = status_of(core);
  EXPECT_EQ(s.last_result, ProtocolError::unknown_request);
  EXPECT_EQ(s.last_request, 0x7E);

  SetupPacket class_request{0x21, static_cast<std::uint8_t>(Request::configure), 0, 0, kConfigureSize};
  EXPECT_EQ(core.on_setup(class_request, 0, Out(reply)).action, SetupAction::stall);
  EXPECT_EQ(status_of(core).last_result, ProtocolError::unknown_request);

  EXPECT_EQ(core.on_setup(in_setup(Request::configure, kConfigureSize), 0, Out(reply)).action, SetupAction::stall);
  EXPECT_EQ(status_of(core).last_result, ProtocolError::wrong_direction);
  EXPECT_EQ(core.on_setup(out_setup(Request::ping, kPingReplySize), 0, Out(reply)).action, SetupAction::stall);
  EXPECT_EQ(status_of(core).last_result, ProtocolError::wrong_direction);

  EXPECT_EQ(core.on_setup(out_setup(Request::configure, kConfigureSize - 1), 0, Out(reply)).action, SetupAction::stall);
  EXPECT_EQ(status_of(core).last_result, ProtocolError::bad_setup_length);
  EXPECT_EQ(core.on_setup(in_setup(Request::get_version, 64), 0, Out(reply)).action, SetupAction::stall);
  EXPECT_EQ(status_of(core).last_result, ProtocolError::bad_setup_length);

  Bytes corrupt = encoded(configure(1'000'000));
  corrupt[10] ^= 0xFF;
  send(core, Request::configure, corrupt);
  EXPECT_EQ(status_of(core).last_result, ProtocolError::bad_crc);
  EXPECT_EQ(core.state(), DeviceState::idle);

  send(core, Request::configure, encoded(configure(1'000'000, 0, 0b10)));
  EXPECT_EQ(status_of(core).last_result, ProtocolError::output_not_present);

  send(core, Request::configure, encoded(configure(50'000)));  // 20 kHz > max_rate_hz 10 kHz
  EXPECT_EQ(status_of(core).last_result, ProtocolError::bad_period);

  Configure zero_width = configure(1'000'000);
  zero_width.pulse_width_ns = 0;
  send(core, Request::configure, encoded(zero_width));
  EXPECT_EQ(status_of(core).last_result, ProtocolError::bad_width);
  EXPECT_EQ(core.state(), DeviceState::idle);

  send(core, Request::configure, encoded(configure(1'000'000)));
  send(core, Request::start, encoded(Start{1}));
  EXPECT_EQ(core.state(), DeviceState::running);
  send(core, Request::configure, encoded(configure(2'000'000)));
  EXPECT_EQ(status_of(core).last_result, ProtocolError::already_running);
  EXPECT_EQ(core.configuration().period_ns, 1'000'000u);
  send(core, Request::start, encoded(Start{2}));
  EXPECT_EQ(status_of(core).last_result, ProtocolError::already_running);
  EXPECT_EQ(status_of(core).session, 1u);
  EXPECT_EQ(status_of(core).command_count, 15u);
}

TEST(TriggerDeviceCore, ResetIsPowerUp) {
  DeviceCore core(identity());
  send(core, Request::configure, encoded(configure(1'000'000)));
  send(core, Request::start, encoded(Start{5}), 0);
  core.tick(10'000'000);
  ASSERT_GT(core.queued(), 0u);
  core.reset();
  EXPECT_EQ(core.state(), DeviceState::idle);
  EXPECT_EQ(core.queued(), 0u);
  EXPECT_EQ(core.next_pulse_ns(), -1);
  const StatusReply s = status_of(core);
  EXPECT_EQ(s.command_count, 0u);
  EXPECT_EQ(s.session, 0u);
}

TEST(TriggerDeviceCore, RestartDiscardsTheEarlierRunsRecords) {
  DeviceCore core(identity());
  send(core, Request::configure, encoded(configure(1'000'000)));
  send(core, Request::start, encoded(Start{1}), 0);
  core.tick(5'000'000);
  send(core, Request::stop, encoded(Stop{}));
  send(core, Request::start, encoded(Start{2}), 5'000'000);
  core.tick(7'000'000);
  const std::vector<EventRecord> events = drain(core);
  ASSERT_EQ(events.size(), 2u);
  EXPECT_EQ(events[0].session, 2u);
  EXPECT_EQ(events[0].sequence, 0u);
  EXPECT_EQ(events[0].device_ns, 6'000'000);
}

}  // namespace
