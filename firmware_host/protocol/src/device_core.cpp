#include "dartcatch/firmware_host/protocol/device_core.hpp"

namespace dartcatch::firmware_host::protocol {
namespace {

constexpr std::uint8_t kDirectionIn = 0x80;
constexpr std::uint8_t kTypeMask = 0x60;
constexpr std::uint8_t kTypeVendor = 0x40;

std::size_t message_size(Request r) {
  switch (r) {
    case Request::get_version: return kVersionReplySize;
    case Request::configure: return kConfigureSize;
    case Request::start: return kStartSize;
    case Request::stop: return kStopSize;
    case Request::ping: return kPingReplySize;
    case Request::get_status: return kStatusReplySize;
  }
  return 0;
}

bool is_in(Request r) { return r == Request::get_version || r == Request::ping || r == Request::get_status; }

bool known(std::uint8_t request) {
  return request >= static_cast<std::uint8_t>(Request::get_version) && request <= static_cast<std::uint8_t>(Request::get_status);
}

}  // namespace

DeviceCore::DeviceCore(const DeviceIdentity& identity) : identity_(identity) {}

void DeviceCore::reset() {
  state_ = DeviceState::idle;
  config_ = Configure{};
  status_ = StatusReply{};
  next_pulse_ns_ = 0;
  pending_dropped_ = 0;
  head_ = 0;
  queued_ = 0;
}

void DeviceCore::finish_command(std::uint8_t request, ProtocolError result) {
  status_.last_request = request;
  status_.last_result = result;
  ++status_.command_count;
  status_.state = state_;
}

SetupResult DeviceCore::on_setup(const SetupPacket& setup, std::int64_t device_now_ns, Out reply) {
  const auto refuse = [&](ProtocolError e) {
    finish_command(setup.request, e);
    return SetupResult{SetupAction::stall, 0};
  };
  if ((setup.request_type & kTypeMask) != kTypeVendor || !known(setup.request)) return refuse(ProtocolError::unknown_request);
  const auto request = static_cast<Request>(setup.request);
  const bool in = (setup.request_type & kDirectionIn) != 0;
  if (in != is_in(request)) return refuse(ProtocolError::wrong_direction);
  if (setup.length != message_size(request)) return refuse(ProtocolError::bad_setup_length);
  if (!in) return SetupResult{SetupAction::read_data, 0};
  if (reply.size() < message_size(request)) return refuse(ProtocolError::buffer_too_small);

  std::size_t size = 0;
  switch (request) {
    case Request::get_version: {
      VersionReply v;
      v.protocol_version = identity_.protocol_version;
      v.capabilities = identity_.capabilities;
      v.outputs = identity_.outputs;
      v.max_rate_hz = identity_.max_rate_hz;
      v.firmware = identity_.firmware;
      v.firmware[kFirmwareStringSize - 1] = '\0';
      size = encode(v, reply);
      break;
    }
    case Request::ping:
      size = encode(PingReply{setup.value, device_now_ns}, reply, identity_.protocol_version);
      break;
    case Request::get_status:
      status_.state = state_;
      size = encode(status_, reply, identity_.protocol_version);
      break;
    default: break;
  }
  return SetupResult{SetupAction::reply, size};
}

void DeviceCore::on_data(const SetupPacket& setup, In data, std::int64_t device_now_ns) {
  ProtocolError result = ProtocolError::unknown_request;
  switch (static_cast<Request>(setup.request)) {
    case Request::configure: result = apply_configure(data); break;
    case Request::start: result = apply_start(data, device_now_ns); break;
    case Request::stop: result = apply_stop(data); break;
    default: break;
  }
  finish_command(setup.request, result);
}

ProtocolError DeviceCore::apply_configure(In data) {
  Configure c;
  if (const ProtocolError e = decode(data, c); e != ProtocolError::ok) return e;
  if (state_ == DeviceState::running) return ProtocolError::already_running;
  if ((c.enable_mask >> identity_.outputs) != 0) return ProtocolError::output_not_present;
  if (identity_.max_rate_hz != 0 && c.period_ns < 1'000'000'000ull / identity_.max_rate_hz) return ProtocolError::bad_period;
  config_ = c;
  state_ = DeviceState::configured;
  return ProtocolError::ok;
}

ProtocolError DeviceCore::apply_start(In data, std::int64_t device_now_ns) {
  Start s;
  if (const ProtocolError e = decode(data, s); e != ProtocolError::ok) return e;
  if (state_ == DeviceState::idle) return ProtocolError::not_configured;
  if (state_ == DeviceState::running) return ProtocolError::already_running;
  status_.session = s.session;
  status_.next_sequence = 0;
  status_.events_made = 0;
  status_.events_dropped = 0;
  pending_dropped_ = 0;
  head_ = 0;
  queued_ = 0;  // records of an earlier run are stale now
  next_pulse_ns_ = device_now_ns + static_cast<std::int64_t>(config_.period_ns);
  state_ = DeviceState::running;
  return ProtocolError::ok;
}

ProtocolError DeviceCore::apply_stop(In data) {
  Stop s;
  if (const ProtocolError e = decode(data, s); e != ProtocolError::ok) return e;
  if (state_ == DeviceState::running) state_ = DeviceState::configured;
  return ProtocolError::ok;
}

void DeviceCore::push(const EventRecord& record) {
  if (queued_ == kQueueCapacity) {
    ++status_.events_dropped;
    if (pending_dropped_ < 0xFFFF) ++pending_dropped_;
    return;
  }
  EventRecord r = record;
  if (pending_dropped_ != 0) {
    r.flags = static_cast<std::uint16_t>(r.flags | kEventOverflow);
    r.dropped_before = pending_dropped_;
    pending_dropped_ = 0;
  }
  queue_[(head_ + queued_) % kQueueCapacity] = r;
  ++queued_;
}

void DeviceCore::tick(std::int64_t device_now_ns) {
  while (state_ == DeviceState::running && next_pulse_ns_ <= device_now_ns) {
    EventRecord r;
    r.session = status_.session;
    r.sequence = status_.next_sequence++;
    r.device_ns = next_pulse_ns_;
    ++status_.events_made;
    next_pulse_ns_ += static_cast<std::int64_t>(config_.period_ns);
    if (config_.count != 0 && status_.events_made >= config_.count) {
      r.flags = static_cast<std::uint16_t>(r.flags | kEventLast);
      state_ = DeviceState::configured;
    }
    push(r);
  }
  status_.state = state_;
}

std::size_t DeviceCore::take_records(Out out) {
  std::size_t written = 0;
  while (queued_ > 0 && out.size() - written >= kEventRecordSize) {
    written += encode(queue_[head_], out.subspan(written), identity_.protocol_version);
    head_ = (head_ + 1) % kQueueCapacity;
    --queued_;
  }
  return written;
}

}  // namespace dartcatch::firmware_host::protocol
