#include "dartcatch/firmware_host/protocol/messages.hpp"

namespace dartcatch::firmware_host::protocol {
namespace {

// Little-endian field access at fixed offsets; callers have checked the size.
void put8(Out o, std::size_t at, std::uint8_t v) { o[at] = v; }
void put16(Out o, std::size_t at, std::uint16_t v) {
  o[at] = static_cast<std::uint8_t>(v);
  o[at + 1] = static_cast<std::uint8_t>(v >> 8);
}
void put32(Out o, std::size_t at, std::uint32_t v) {
  for (std::size_t i = 0; i < 4; ++i) o[at + i] = static_cast<std::uint8_t>(v >> (8 * i));
}
void put64(Out o, std::size_t at, std::uint64_t v) {
  for (std::size_t i = 0; i < 8; ++i) o[at + i] = static_cast<std::uint8_t>(v >> (8 * i));
}
std::uint16_t get16(In b, std::size_t at) { return static_cast<std::uint16_t>(b[at] | (b[at + 1] << 8)); }
std::uint32_t get32(In b, std::size_t at) {
  std::uint32_t v = 0;
  for (std::size_t i = 0; i < 4; ++i) v |= static_cast<std::uint32_t>(b[at + i]) << (8 * i);
  return v;
}
std::uint64_t get64(In b, std::size_t at) {
  std::uint64_t v = 0;
  for (std::size_t i = 0; i < 8; ++i) v |= static_cast<std::uint64_t>(b[at + i]) << (8 * i);
  return v;
}

constexpr std::size_t kBody = kHeaderSize;

// Header and trailer around a body the caller filled at kBody.
bool begin(Out out, std::size_t size) { return out.size() >= size; }
std::size_t finish(Out out, std::uint8_t version, std::uint8_t kind, std::size_t size) {
  put8(out, 0, version);
  put8(out, 1, kind);
  put16(out, 2, static_cast<std::uint16_t>(size));
  put32(out, size - kCrcSize, crc32(In(out.data(), size - kCrcSize)));
  return size;
}

// The checks every message shares. any_version: the version reply (frozen layout).
ProtocolError check_frame(In in, std::uint8_t kind, std::size_t size, bool any_version = false) {
  if (in.size() < kHeaderSize) return ProtocolError::truncated;
  if (any_version ? in[0] == 0 : in[0] != kProtocolVersion) return ProtocolError::wrong_version;
  if (in[1] != kind) return ProtocolError::wrong_kind;
  const std::size_t length = get16(in, 2);
  if (length != size) return ProtocolError::bad_length;
  if (in.size() < size) return ProtocolError::truncated;
  if (in.size() > size) return ProtocolError::bad_length;
  if (get32(in, size - kCrcSize) != crc32(in.first(size - kCrcSize))) return ProtocolError::bad_crc;
  return ProtocolError::ok;
}

constexpr std::uint8_t kind_of(Request r) { return static_cast<std::uint8_t>(r); }

}  // namespace

const char* to_string(DeviceState state) {
  switch (state) {
    case DeviceState::idle: return "idle";
    case DeviceState::configured: return "configured";
    case DeviceState::running: return "running";
  }
  return "?";
}

std::uint32_t crc32(In bytes) {
  // Bitwise, no table: a few hundred bytes a second do not need one, and firmware keeps its flash.
  std::uint32_t crc = 0xFFFFFFFFu;
  for (const std::uint8_t byte : bytes) {
    crc ^= byte;
    for (int bit = 0; bit < 8; ++bit) crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
  }
  return crc ^ 0xFFFFFFFFu;
}

// --- VersionReply: caps u32, outputs u8, record size u8, reserved u16, max rate u32, firmware[32]
std::size_t encode(const VersionReply& m, Out out) {
  if (!begin(out, kVersionReplySize)) return 0;
  put32(out, kBody + 0, m.capabilities);
  put8(out, kBody + 4, m.outputs);
  put8(out, kBody + 5, m.event_record_size);
  put16(out, kBody + 6, 0);
  put32(out, kBody + 8, m.max_rate_hz);
  for (std::size_t i = 0; i < kFirmwareStringSize; ++i) put8(out, kBody + 12 + i, static_cast<std::uint8_t>(m.firmware[i]));
  return finish(out, m.protocol_version, kind_of(Request::get_version), kVersionReplySize);
}

ProtocolError decode(In in, VersionReply& out) {
  if (const ProtocolError e = check_frame(in, kind_of(Request::get_version), kVersionReplySize, true); e != ProtocolError::ok)
    return e;
  if (get16(in, kBody + 6) != 0) return ProtocolError::reserved_not_zero;
  VersionReply m;
  m.protocol_version = in[0];
  m.capabilities = get32(in, kBody + 0);
  m.outputs = in[kBody + 4];
  m.event_record_size = in[kBody + 5];
  m.max_rate_hz = get32(in, kBody + 8);
  bool terminated = false;
  for (std::size_t i = 0; i < kFirmwareStringSize; ++i) {
    m.firmware[i] = static_cast<char>(in[kBody + 12 + i]);
    if (m.firmware[i] == '\0') terminated = true;
  }
  if (!terminated) return ProtocolError::bad_string;
  out = m;
  return ProtocolError::ok;
}

// --- Configure: period u64, width u32, enable mask u8, reserved u8 u16, count u64,
//     4 x (offset u32, width u32)
std::size_t encode(const Configure& m, Out out, std::uint8_t version) {
  if (!begin(out, kConfigureSize)) return 0;
  put64(out, kBody + 0, m.period_ns);
  put32(out, kBody + 8, m.pulse_width_ns);
  put8(out, kBody + 12, m.enable_mask);
  put8(out, kBody + 13, 0);
  put16(out, kBody + 14, 0);
  put64(out, kBody + 16, m.count);
  for (std::size_t i = 0; i < kMaxOutputs; ++i) {
    put32(out, kBody + 24 + 8 * i, m.outputs[i].offset_ns);
    put32(out, kBody + 28 + 8 * i, m.outputs[i].width_ns);
  }
  return finish(out, version, kind_of(Request::configure), kConfigureSize);
}

ProtocolError check(const Configure& m) {
  if (m.period_ns < static_cast<std::uint64_t>(kMinPeriodNs)) return ProtocolError::bad_period;
  if (m.pulse_width_ns == 0 || m.pulse_width_ns >= m.period_ns) return ProtocolError::bad_width;
  if ((m.enable_mask >> kMaxOutputs) != 0) return ProtocolError::bad_output_mask;
  if ((m.enable_mask & ((1u << kMaxOutputs) - 1)) == 0) return ProtocolError::no_output_enabled;
  for (std::size_t i = 0; i < kMaxOutputs; ++i) {
    if (((m.enable_mask >> i) & 1u) == 0) continue;
    const std::uint64_t width = m.outputs[i].width_ns != 0 ? m.outputs[i].width_ns : m.pulse_width_ns;
    if (static_cast<std::uint64_t>(m.outputs[i].offset_ns) + width >= m.period_ns) return ProtocolError::output_timing;
  }
  return ProtocolError::ok;
}

ProtocolError decode(In in, Configure& out) {
  if (const ProtocolError e = check_frame(in, kind_of(Request::configure), kConfigureSize); e != ProtocolError::ok) return e;
  if (in[kBody + 13] != 0 || get16(in, kBody + 14) != 0) return ProtocolError::reserved_not_zero;
  Configure m;
  m.period_ns = get64(in, kBody + 0);
  m.pulse_width_ns = get32(in, kBody + 8);
  m.enable_mask = in[kBody + 12];
  m.count = get64(in, kBody + 16);
  for (std::size_t i = 0; i < kMaxOutputs; ++i) {
    m.outputs[i].offset_ns = get32(in, kBody + 24 + 8 * i);
    m.outputs[i].width_ns = get32(in, kBody + 28 + 8 * i);
  }
  if (const ProtocolError e = check(m); e != ProtocolError::ok) return e;
  out = m;
  return ProtocolError::ok;
}

// --- Start: session u32.  Stop: reserved u32.
std::size_t encode(const Start& m, Out out, std::uint8_t version) {
  if (!begin(out, kStartSize)) return 0;
  put32(out, kBody, m.session);
  return finish(out, version, kind_of(Request::start), kStartSize);
}

ProtocolError decode(In in, Start& out) {
  if (const ProtocolError e = check_frame(in, kind_of(Request::start), kStartSize); e != ProtocolError::ok) return e;
  out.session = get32(in, kBody);
  return ProtocolError::ok;
}

std::size_t encode(const Stop&, Out out, std::uint8_t version) {
  if (!begin(out, kStopSize)) return 0;
  put32(out, kBody, 0);
  return finish(out, version, kind_of(Request::stop), kStopSize);
}

ProtocolError decode(In in, Stop&) {
  if (const ProtocolError e = check_frame(in, kind_of(Request::stop), kStopSize); e != ProtocolError::ok) return e;
  if (get32(in, kBody) != 0) return ProtocolError::reserved_not_zero;
  return ProtocolError::ok;
}

// --- PingReply: ping id u16, reserved u16, device time i64
std::size_t encode(const PingReply& m, Out out, std::uint8_t version) {
  if (!begin(out, kPingReplySize)) return 0;
  put16(out, kBody + 0, m.ping_id);
  put16(out, kBody + 2, 0);
  put64(out, kBody + 4, static_cast<std::uint64_t>(m.device_ns));
  return finish(out, version, kind_of(Request::ping), kPingReplySize);
}

ProtocolError decode(In in, PingReply& out) {
  if (const ProtocolError e = check_frame(in, kind_of(Request::ping), kPingReplySize); e != ProtocolError::ok) return e;
  if (get16(in, kBody + 2) != 0) return ProtocolError::reserved_not_zero;
  out.ping_id = get16(in, kBody + 0);
  out.device_ns = static_cast<std::int64_t>(get64(in, kBody + 4));
  return ProtocolError::ok;
}

// --- StatusReply: state u8, last request u8, last result u8, reserved u8, command count u32,
//     session u32, next sequence u64, events made u64, events dropped u64
std::size_t encode(const StatusReply& m, Out out, std::uint8_t version) {
  if (!begin(out, kStatusReplySize)) return 0;
  put8(out, kBody + 0, static_cast<std::uint8_t>(m.state));
  put8(out, kBody + 1, m.last_request);
  put8(out, kBody + 2, static_cast<std::uint8_t>(m.last_result));
  put8(out, kBody + 3, 0);
  put32(out, kBody + 4, m.command_count);
  put32(out, kBody + 8, m.session);
  put64(out, kBody + 12, m.next_sequence);
  put64(out, kBody + 20, m.events_made);
  put64(out, kBody + 28, m.events_dropped);
  return finish(out, version, kind_of(Request::get_status), kStatusReplySize);
}

ProtocolError decode(In in, StatusReply& out) {
  if (const ProtocolError e = check_frame(in, kind_of(Request::get_status), kStatusReplySize); e != ProtocolError::ok) return e;
  if (in[kBody + 3] != 0) return ProtocolError::reserved_not_zero;
  if (in[kBody + 0] > static_cast<std::uint8_t>(DeviceState::running)) return ProtocolError::bad_state;
  StatusReply m;
  m.state = static_cast<DeviceState>(in[kBody + 0]);
  m.last_request = in[kBody + 1];
  m.last_result = static_cast<ProtocolError>(in[kBody + 2]);
  m.command_count = get32(in, kBody + 4);
  m.session = get32(in, kBody + 8);
  m.next_sequence = get64(in, kBody + 12);
  m.events_made = get64(in, kBody + 20);
  m.events_dropped = get64(in, kBody + 28);
  out = m;
  return ProtocolError::ok;
}

// --- EventRecord: session u32, sequence u64, device time i64, flags u16, dropped before u16
std::size_t encode(const EventRecord& m, Out out, std::uint8_t version) {
  if (!begin(out, kEventRecordSize)) return 0;
  put32(out, kBody + 0, m.session);
  put64(out, kBody + 4, m.sequence);
  put64(out, kBody + 12, static_cast<std::uint64_t>(m.device_ns));
  put16(out, kBody + 20, m.flags);
  put16(out, kBody + 22, m.dropped_before);
  return finish(out, version, kEventKind, kEventRecordSize);
}

ProtocolError decode(In in, EventRecord& out) {
  if (const ProtocolError e = check_frame(in, kEventKind, kEventRecordSize); e != ProtocolError::ok) return e;
  EventRecord m;
  m.session = get32(in, kBody + 0);
  m.sequence = get64(in, kBody + 4);
  m.device_ns = static_cast<std::int64_t>(get64(in, kBody + 12));
  m.flags = get16(in, kBody + 20);
  m.dropped_before = get16(in, kBody + 22);
  if ((m.flags & ~(kEventOverflow | kEventLate | kEventLast)) != 0) return ProtocolError::reserved_not_zero;
  if (((m.flags & kEventOverflow) != 0) != (m.dropped_before != 0)) return ProtocolError::reserved_not_zero;
  out = m;
  return ProtocolError::ok;
}

}  // namespace dartcatch::firmware_host::protocol
