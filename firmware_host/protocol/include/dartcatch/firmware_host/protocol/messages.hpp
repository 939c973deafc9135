#pragma once
// The protocol's messages as plain structs, and their wire form: little-endian, fixed sizes,
//   header  [0] version u8  [1] kind u8  [2..3] length u16 (whole message)
//   body    per kind (docs/trigger-usb-protocol.md)
//   trailer CRC-32 (IEEE 802.3, reflected, init/xorout 0xFFFFFFFF) of everything before it
// encode_*() writes into the caller's buffer and returns the size (0: buffer too small).
// decode_*() checks, in this order, header present, version, kind, length, CRC, then every
// field, and returns the first fault as a ProtocolError; `out` is only valid on ok.
// No allocation, no exceptions, no OS: firmware shares this file.
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "dartcatch/firmware_host/protocol/constants.hpp"
#include "dartcatch/firmware_host/protocol/protocol_error.hpp"

namespace dartcatch::firmware_host::protocol {

enum class DeviceState : std::uint8_t { idle = 0, configured = 1, running = 2 };
const char* to_string(DeviceState state);

// GET_VERSION reply. Its layout is frozen for every protocol version, so a host can always
// read which version a device speaks and name it in its refusal.
struct VersionReply {
  std::uint8_t protocol_version = kProtocolVersion;  // = the header's version byte
  std::uint32_t capabilities = 0;
  std::uint8_t outputs = 0;  // outputs the device has (1..kMaxOutputs)
  std::uint8_t event_record_size = static_cast<std::uint8_t>(kEventRecordSize);
  std::uint32_t max_rate_hz = 0;
  std::array<char, kFirmwareStringSize> firmware{};  // NUL-terminated, NUL-padded
};

struct OutputTiming {
  std::uint32_t offset_ns = 0;  // after the trigger's nominal time
  std::uint32_t width_ns = 0;   // 0: Configure::pulse_width_ns
};

struct Configure {
  std::uint64_t period_ns = 0;
  std::uint32_t pulse_width_ns = 0;
  std::uint8_t enable_mask = 0;  // bit i: output i pulses
  std::uint64_t count = 0;       // pulses, then stop; 0: until STOP
  std::array<OutputTiming, kMaxOutputs> outputs{};
};

struct Start {
  std::uint32_t session = 0;  // echoed in every event record of this run
};

struct Stop {};

struct PingReply {
  std::uint16_t ping_id = 0;   // the SETUP's wValue
  std::int64_t device_ns = 0;  // device clock when the SETUP arrived
};

struct StatusReply {
  DeviceState state = DeviceState::idle;
  std::uint8_t last_request = 0;                   // bRequest of the last OUT request (or refused one)
  ProtocolError last_result = ProtocolError::ok;   // its outcome
  std::uint32_t command_count = 0;                 // OUT requests handled (accepted or refused)
  std::uint32_t session = 0;
  std::uint64_t next_sequence = 0;
  std::uint64_t events_made = 0;                   // pulses since START
  std::uint64_t events_dropped = 0;                // records lost because the IN queue was full
};

struct EventRecord {
  std::uint32_t session = 0;
  std::uint64_t sequence = 0;  // 0, 1, 2, ... from START
  std::int64_t device_ns = 0;  // device clock of output 0's rising edge
  std::uint16_t flags = 0;     // kEventOverflow | kEventLate | kEventLast
  std::uint16_t dropped_before = 0;  // with kEventOverflow: records dropped just before this one
};

std::uint32_t crc32(std::span<const std::uint8_t> bytes);

using Out = std::span<std::uint8_t>;
using In = std::span<const std::uint8_t>;

std::size_t encode(const VersionReply& m, Out out);  // header version = m.protocol_version
std::size_t encode(const Configure& m, Out out, std::uint8_t version = kProtocolVersion);
std::size_t encode(const Start& m, Out out, std::uint8_t version = kProtocolVersion);
std::size_t encode(const Stop& m, Out out, std::uint8_t version = kProtocolVersion);
std::size_t encode(const PingReply& m, Out out, std::uint8_t version = kProtocolVersion);
std::size_t encode(const StatusReply& m, Out out, std::uint8_t version = kProtocolVersion);
std::size_t encode(const EventRecord& m, Out out, std::uint8_t version = kProtocolVersion);

// Any version >= 1 is accepted here (the caller compares); everything else is checked.
ProtocolError decode(In in, VersionReply& out);
ProtocolError decode(In in, Configure& out);
ProtocolError decode(In in, Start& out);
ProtocolError decode(In in, Stop& out);
ProtocolError decode(In in, PingReply& out);
ProtocolError decode(In in, StatusReply& out);
ProtocolError decode(In in, EventRecord& out);

// The field checks of a Configure, also used by the host before it sends one.
ProtocolError check(const Configure& m);

}  // namespace dartcatch::firmware_host::protocol
