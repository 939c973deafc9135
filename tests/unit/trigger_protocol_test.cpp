// The USB trigger protocol's wire format (firmware_host/protocol): every message round-trips, and
// every malformed one is refused with its own error code.
#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <cstring>
#include <set>
#include <string>
#include <vector>

#include "dartcatch/firmware_host/protocol/messages.hpp"

namespace {

using namespace dartcatch::firmware_host::protocol;
using Bytes = std::vector<std::uint8_t>;

template <typename M>
Bytes encoded(const M& m) {
  Bytes b(kMaxMessageSize);
  const std::size_t n = encode(m, Out(b));
  EXPECT_GT(n, 0u);
  b.resize(n);
  return b;
}

// Re-computes the CRC after a test changed a field, so the field check is what fails.
void reseal(Bytes& b) {
  const std::uint32_t crc = crc32(In(b.data(), b.size() - kCrcSize));
  for (std::size_t i = 0; i < 4; ++i) b[b.size() - 4 + i] = static_cast<std::uint8_t>(crc >> (8 * i));
}

Configure valid_configure() {
  Configure c;
  c.period_ns = 2'000'000;
  c.pulse_width_ns = 100'000;
  c.enable_mask = 0b0101;
  c.count = 1234;
  c.outputs[0] = {0, 0};
  c.outputs[2] = {500'000, 200'000};
  return c;
}

VersionReply valid_version() {
  VersionReply v;
  v.capabilities = kCapPing | kCapPulseCount;
  v.outputs = 4;
  v.max_rate_hz = 10'000;
  std::strncpy(v.firmware.data(), "dartcatch-trigger 1.2.3", v.firmware.size() - 1);
  return v;
}

TEST(TriggerProtocol, Crc32IsTheIeeeCheckValue) {
  const char* text = "123456789";
  EXPECT_EQ(crc32(In(reinterpret_cast<const std::uint8_t*>(text), 9)), 0xCBF43926u);
}

TEST(TriggerProtocol, SizesAreTheDocumentedOnes) {
  EXPECT_EQ(encoded(valid_version()).size(), 52u);
  EXPECT_EQ(encoded(valid_configure()).size(), 64u);
  EXPECT_EQ(encoded(Start{7}).size(), 12u);
  EXPECT_EQ(encoded(Stop{}).size(), 12u);
  EXPECT_EQ(encoded(PingReply{1, 2}).size(), 20u);
  EXPECT_EQ(encoded(StatusReply{}).size(), 44u);
  EXPECT_EQ(encoded(EventRecord{}).size(), 32u);
}

TEST(TriggerProtocol, HeaderIsLittleEndianVersionKindLength) {
  const Bytes b = encoded(valid_configure());
  EXPECT_EQ(b[0], kProtocolVersion);
  EXPECT_EQ(b[1], static_cast<std::uint8_t>(Request::configure));
  EXPECT_EQ(b[2], 64);
  EXPECT_EQ(b[3], 0);
  EXPECT_EQ(b[4], 0x80);  // period 2'000'000 = 0x001E8480, low byte first
  EXPECT_EQ(b[5], 0x84);
  EXPECT_EQ(b[6], 0x1E);
}

TEST(TriggerProtocol, EveryMessageRoundTrips) {
  VersionReply v;
  ASSERT_EQ(decode(In(encoded(valid_version())), v), ProtocolError::ok);
  EXPECT_EQ(v.protocol_version, kProtocolVersion);
  EXPECT_EQ(v.capabilities, kCapPing | kCapPulseCount);
  EXPECT_EQ(v.outputs, 4);
  EXPECT_EQ(v.max_rate_hz, 10'000u);
  EXPECT_STREQ(v.firmware.data(), "dartcatch-trigger 1.2.3");

  Configure c;
  ASSERT_EQ(decode(In(encoded(valid_configure())), c), ProtocolError::ok);
  EXPECT_EQ(c.period_ns, 2'000'000u);
  EXPECT_EQ(c.pulse_width_ns, 100'000u);
  EXPECT_EQ(c.enable_mask, 0b0101);
  EXPECT_EQ(c.count, 1234u);
  EXPECT_EQ(c.outputs[2].offset_ns, 500'000u);
  EXPECT_EQ(c.outputs[2].width_ns, 200'000u);

  Start s;
  ASSERT_EQ(decode(In(encoded(Start{0xDEADBEEF})), s), ProtocolError::ok);
  EXPECT_EQ(s.session, 0xDEADBEEFu);
  Stop st;
  EXPECT_EQ(decode(In(encoded(Stop{})), st), ProtocolError::ok);

  PingReply p;
  ASSERT_EQ(decode(In(encoded(PingReply{0xBEEF, -123456789012345})), p), ProtocolError::ok);
  EXPECT_EQ(p.ping_id, 0xBEEF);
  EXPECT_EQ(p.device_ns, -123456789012345);

  StatusReply in_status;
  in_status.state = DeviceState::running;
  in_status.last_request = static_cast<std::uint8_t>(Request::start);
  in_status.last_result = ProtocolError::output_timing;
  in_status.command_count = 77;
  in_status.session = 9;
  in_status.next_sequence = 1ull << 40;
  in_status.events_made = 5;
  in_status.events_dropped = 3;
  StatusReply out_status;
  ASSERT_EQ(decode(In(encoded(in_status)), out_status), ProtocolError::ok);
  EXPECT_EQ(out_status.state, DeviceState::running);
  EXPECT_EQ(out_status.last_result, ProtocolError::output_timing);
  EXPECT_EQ(out_status.command_count, 77u);
  EXPECT_EQ(out_status.next_sequence, 1ull << 40);
  EXPECT_EQ(out_status.events_dropped, 3u);

  EventRecord e{42, 0x0102030405060708ull, 987654321012, kEventOverflow | kEventLast, 17};
  EventRecord d;
  ASSERT_EQ(decode(In(encoded(e)), d), ProtocolError::ok);
  EXPECT_EQ(d.session, 42u);
  EXPECT_EQ(d.sequence, 0x0102030405060708ull);
  EXPECT_EQ(d.device_ns, 987654321012);
  EXPECT_EQ(d.flags, kEventOverflow | kEventLast);
  EXPECT_EQ(d.dropped_before, 17);
}

// The frame checks every kind shares, run over every kind.
template <typename M>
void expect_frame_faults_rejected(const M& valid) {
  const Bytes good = encoded(valid);
  M out;
  ASSERT_EQ(decode(In(good), out), ProtocolError::ok);
  for (std::size_t n = 0; n < good.size(); ++n)
    EXPECT_EQ(decode(In(good.data(), n), out), ProtocolError::truncated) << "prefix of " << n << " bytes";
  Bytes longer = good;
  longer.push_back(0);
  EXPECT_EQ(decode(In(longer), out), ProtocolError::bad_length);
  Bytes length = good;
  length[2] = static_cast<std::uint8_t>(length[2] + 1);
  EXPECT_EQ(decode(In(length), out), ProtocolError::bad_length);
  Bytes kind = good;
  kind[1] ^= 0x20;
  EXPECT_EQ(decode(In(kind), out), ProtocolError::wrong_kind);
  Bytes version = good;
  version[0] = 0;
  EXPECT_EQ(decode(In(version), out), ProtocolError::wrong_version);
  for (std::size_t i = kHeaderSize; i < good.size(); ++i) {
    Bytes flipped = good;
    flipped[i] ^= 0x01;
    EXPECT_EQ(decode(In(flipped), out), ProtocolError::bad_crc) << "bit 0 of byte " << i;
  }
}

TEST(TriggerProtocol, FrameFaultsOfEveryKindAreRejected) {
  expect_frame_faults_rejected(valid_version());
  expect_frame_faults_rejected(valid_configure());
  expect_frame_faults_rejected(Start{3});
  expect_frame_faults_rejected(Stop{});
  expect_frame_faults_rejected(PingReply{5, 6});
  expect_frame_faults_rejected(StatusReply{});
  expect_frame_faults_rejected(EventRecord{1, 2, 3, 0, 0});
}

TEST(TriggerProtocol, AnotherVersionIsRefusedExceptInTheVersionReply) {
  Bytes start = encoded(Start{1});
  start[0] = kProtocolVersion + 1;
  reseal(start);
  Start s;
  EXPECT_EQ(decode(In(start), s), ProtocolError::wrong_version);

  Bytes event(kEventRecordSize);
  ASSERT_EQ(encode(EventRecord{}, Out(event), kProtocolVersion + 1), kEventRecordSize);
  EventRecord e;
  EXPECT_EQ(decode(In(event), e), ProtocolError::wrong_version);

  // The version reply's layout is frozen: a host of version 1 reads a version-2 device's reply
  // and can name the version it refuses.
  VersionReply v2 = valid_version();
  v2.protocol_version = 2;
  VersionReply v;
  ASSERT_EQ(decode(In(encoded(v2)), v), ProtocolError::ok);
  EXPECT_EQ(v.protocol_version, 2);
}

TEST(TriggerProtocol, BadConfigureFieldsAreRejectedEachWithItsCode) {
  struct Case {
    const char* what;
    void (*change)(Configure&);
    ProtocolError expected;
  };
  const Case cases[] = {
      {"period below 1 us", [](Configure& c) { c.period_ns = 999; }, ProtocolError::bad_period},
      {"width 0", [](Configure& c) { c.pulse_width_ns = 0; }, ProtocolError::bad_width},
      {"width = period", [](Configure& c) { c.pulse_width_ns = 2'000'000; }, ProtocolError::bad_width},
      {"no output", [](Configure& c) { c.enable_mask = 0; }, ProtocolError::no_output_enabled},
      {"output 4", [](Configure& c) { c.enable_mask = 0x11; }, ProtocolError::bad_output_mask},
      {"offset + width past the period", [](Configure& c) { c.outputs[2].offset_ns = 1'850'000; }, ProtocolError::output_timing},
      {"own width past the period", [](Configure& c) { c.outputs[0].width_ns = 2'000'000; }, ProtocolError::output_timing},
  };
  for (const Case& k : cases) {
    Configure bad = valid_configure();
    k.change(bad);
    Configure out;
    EXPECT_EQ(decode(In(encoded(bad)), out), k.expected) << k.what;
    EXPECT_EQ(check(bad), k.expected) << k.what;
  }
  // A disabled output's timing does not matter.
  Configure off = valid_configure();
  off.outputs[3].offset_ns = 0xFFFFFFFF;
  Configure out;
  EXPECT_EQ(decode(In(encoded(off)), out), ProtocolError::ok);
}

TEST(TriggerProtocol, ReservedBytesAndBadValuesAreRejected) {
  Configure c;
  Bytes configure = encoded(valid_configure());
  configure[kHeaderSize + 13] = 1;
  reseal(configure);
  EXPECT_EQ(decode(In(configure), c), ProtocolError::reserved_not_zero);

  Stop s;
  Bytes stop = encoded(Stop{});
  stop[kHeaderSize] = 1;
  reseal(stop);
  EXPECT_EQ(decode(In(stop), s), ProtocolError::reserved_not_zero);

  PingReply p;
  Bytes ping = encoded(PingReply{1, 2});
  ping[kHeaderSize + 2] = 1;
  reseal(ping);
  EXPECT_EQ(decode(In(ping), p), ProtocolError::reserved_not_zero);

  StatusReply st;
  Bytes status = encoded(StatusReply{});
  status[kHeaderSize + 0] = 3;  // no such state
  reseal(status);
  EXPECT_EQ(decode(In(status), st), ProtocolError::bad_state);
  status = encoded(StatusReply{});
  status[kHeaderSize + 3] = 1;
  reseal(status);
  EXPECT_EQ(decode(In(status), st), ProtocolError::reserved_not_zero);

  VersionReply v;
  Bytes version = encoded(valid_version());
  for (std::size_t i = 0; i < kFirmwareStringSize; ++i) version[kHeaderSize + 12 + i] = 'x';
  reseal(version);
  EXPECT_EQ(decode(In(version), v), ProtocolError::bad_string);
  version = encoded(valid_version());
  version[kHeaderSize + 6] = 1;
  reseal(version);
  EXPECT_EQ(decode(In(version), v), ProtocolError::reserved_not_zero);
  version = encoded(valid_version());
  version[0] = 0;
  reseal(version);
  EXPECT_EQ(decode(In(version), v), ProtocolError::wrong_version);

  EventRecord e;
  EXPECT_EQ(decode(In(encoded(EventRecord{1, 2, 3, 0x8000, 0})), e), ProtocolError::reserved_not_zero);
  EXPECT_EQ(decode(In(encoded(EventRecord{1, 2, 3, kEventOverflow, 0})), e), ProtocolError::reserved_not_zero);
  EXPECT_EQ(decode(In(encoded(EventRecord{1, 2, 3, 0, 5})), e), ProtocolError::reserved_not_zero);
}

TEST(TriggerProtocol, EncodeRefusesASmallBuffer) {
  std::array<std::uint8_t, 63> small{};
  EXPECT_EQ(encode(valid_configure(), Out(small)), 0u);
  EXPECT_EQ(encode(EventRecord{}, Out(small.data(), 31)), 0u);
}

TEST(TriggerProtocol, EveryErrorHasItsOwnText) {
  std::set<std::string> texts;
  for (int e = 0; e <= static_cast<int>(ProtocolError::bad_state); ++e) {
    const std::string text = to_string(static_cast<ProtocolError>(e));
    EXPECT_NE(text, "unknown protocol error") << e;
    texts.insert(text);
  }
  EXPECT_EQ(texts.size(), static_cast<std::size_t>(ProtocolError::bad_state) + 1);
}

}  // namespace
