// Encoding and decoding of the dartcatch CAN messages. The bit layout here and the DBC file
// (deploy/dartcatch.dbc) describe the same thing; tests decode this code's frames with a
// reader of the DBC file to keep them in step.
#include "dartcatch/drivers/can/protocol.hpp"

#include <cstdio>
#include <optional>
#include <span>

#include "bit_field.hpp"
#include "dartcatch/drivers/can/e2e.hpp"

namespace dartcatch::can {

namespace {

using detail::get_bits;
using detail::payload_word;
using detail::put_bits;
using detail::sign_extend;
using detail::store_word;
using detail::to_raw;

constexpr int kPositionBits = 14;

std::span<const std::uint8_t> after_crc(const CanFrame& f) { return {f.data.data() + 1, f.len - 1U}; }

void seal(CanFrame& f) { f.data[0] = e2e_crc8(f.id, after_crc(f)); }

std::unexpected<DecodeError> reject(DecodeProblem problem, std::uint32_t id, int detail = 0,
                                    const char* field = "") {
  return std::unexpected(DecodeError{problem, id, detail, field});
}

// Length, format and CRC: what every message checks before its fields.
std::optional<DecodeError> check_envelope(const CanFrame& f, std::uint32_t id, std::uint8_t len, bool fd) {
  if (f.id != id) return DecodeError{DecodeProblem::wrong_id, f.id, static_cast<int>(id), ""};
  if (f.fd != fd) return DecodeError{DecodeProblem::wrong_format, id, f.fd ? 1 : 0, ""};
  if (f.len != len) return DecodeError{DecodeProblem::wrong_length, id, f.len, ""};
  if (f.data[0] != e2e_crc8(f.id, after_crc(f))) return DecodeError{DecodeProblem::bad_crc, id, f.data[0], ""};
  return std::nullopt;
}

CanFrame frame_for(std::uint32_t id, std::uint8_t len, bool fd) {
  CanFrame f;
  f.id = id;
  f.len = len;
  f.fd = fd;
  return f;
}

std::uint64_t position_raw(double mm, bool& clamped) {
  const std::int64_t raw = to_raw(mm, scale::kPositionMm, -scale::kPositionRawMax, scale::kPositionRawMax, clamped);
  return static_cast<std::uint64_t>(raw) & ((1U << kPositionBits) - 1U);
}

// A 14-bit position: -8192 is never sent, so it is a corrupt frame's mark.
std::optional<double> position_mm(std::uint64_t word, int start) {
  const std::int64_t raw = sign_extend(get_bits(word, start, kPositionBits), kPositionBits);
  if (raw < -scale::kPositionRawMax) return std::nullopt;
  return static_cast<double>(raw) * scale::kPositionMm;
}

}  // namespace

std::string describe(const DecodeError& e) {
  char id[16];
  std::snprintf(id, sizeof id, "0x%03X", static_cast<unsigned>(e.id));
  switch (e.problem) {
    case DecodeProblem::wrong_id: {
      char expected[16];
      std::snprintf(expected, sizeof expected, "0x%03X", static_cast<unsigned>(e.detail));
      return std::string(id) + ": not the expected message " + expected;
    }
    case DecodeProblem::wrong_length:
      return std::string(id) + ": payload length " + std::to_string(e.detail) + " is wrong for this message";
    case DecodeProblem::wrong_format:
      return std::string(id) + (e.detail != 0 ? ": CAN FD frame where a classic frame was expected"
                                              : ": classic frame where a CAN FD frame was expected");
    case DecodeProblem::bad_crc:
      return std::string(id) + ": E2E CRC mismatch (got 0x" + [&] {
        char b[8];
        std::snprintf(b, sizeof b, "%02X", static_cast<unsigned>(e.detail));
        return std::string(b);
      }() + ")";
    case DecodeProblem::raw_out_of_range:
      return std::string(id) + ": field " + e.field + " raw value " + std::to_string(e.detail) + " is out of range";
  }
  return std::string(id) + ": undecodable";
}

CanFrame encode_setpoint(const SetpointFields& in, std::uint32_t id, bool fd) noexcept {
  CanFrame f = frame_for(id, fd ? kSetpointFdPayload : kClassicPayload, fd);
  bool position_clamped = in.position_clamped;
  bool timing_clamped = in.timing_clamped;
  std::uint64_t w = 0;
  put_bits(w, 8, 4, in.counter);
  put_bits(w, 12, 4, in.track);
  put_bits(w, 16, kPositionBits, position_raw(in.x_mm, position_clamped));
  put_bits(w, 30, kPositionBits, position_raw(in.y_mm, position_clamped));
  put_bits(w, 44, 12,
           static_cast<std::uint64_t>(to_raw(in.time_to_impact_ms, scale::kTimeToImpactMs, 0,
                                             scale::kTimeToImpactRawMax, timing_clamped)));
  put_bits(w, 56, 6,
           static_cast<std::uint64_t>(to_raw(in.sigma_mm, scale::kSigmaMm, 0, scale::kSigmaRawMax, timing_clamped)));
  put_bits(w, 62, 1, position_clamped ? 1 : 0);
  put_bits(w, 63, 1, timing_clamped ? 1 : 0);
  store_word(f, w);
  if (fd) {
    std::uint64_t x = 0;
    put_bits(x, 0, 32, in.trigger_sequence);
    put_bits(x, 32, 16, in.track_id);
    put_bits(x, 48, 16, in.sequence);
    store_word(f, x, 8);
  }
  seal(f);
  return f;
}

Decoded<SetpointFields> decode_setpoint(const CanFrame& f, std::uint32_t id) noexcept {
  const std::uint8_t len = f.fd ? kSetpointFdPayload : kClassicPayload;
  if (auto problem = check_envelope(f, id, len, f.fd)) return std::unexpected(*problem);
  const std::uint64_t w = payload_word(f);
  SetpointFields out;
  out.counter = static_cast<std::uint8_t>(get_bits(w, 8, 4));
  out.track = static_cast<std::uint8_t>(get_bits(w, 12, 4));
  const auto x = position_mm(w, 16);
  if (!x) return reject(DecodeProblem::raw_out_of_range, id, -8192, "x");
  const auto y = position_mm(w, 30);
  if (!y) return reject(DecodeProblem::raw_out_of_range, id, -8192, "y");
  out.x_mm = *x;
  out.y_mm = *y;
  out.time_to_impact_ms = static_cast<double>(get_bits(w, 44, 12)) * scale::kTimeToImpactMs;
  out.sigma_mm = static_cast<double>(get_bits(w, 56, 6)) * scale::kSigmaMm;
  out.position_clamped = get_bits(w, 62, 1) != 0;
  out.timing_clamped = get_bits(w, 63, 1) != 0;
  if (f.fd) {
    const std::uint64_t x8 = payload_word(f, 8);
    out.extended = true;
    out.trigger_sequence = static_cast<std::uint32_t>(get_bits(x8, 0, 32));
    out.track_id = static_cast<std::uint16_t>(get_bits(x8, 32, 16));
    out.sequence = static_cast<std::uint16_t>(get_bits(x8, 48, 16));
  }
  return out;
}

CanFrame encode_heartbeat(const HeartbeatFields& in, std::uint32_t id) noexcept {
  CanFrame f = frame_for(id, kClassicPayload, false);
  std::uint64_t w = 0;
  put_bits(w, 8, 4, in.counter);
  put_bits(w, 12, 4, static_cast<std::uint64_t>(in.state));
  put_bits(w, 16, 8, in.faults);
  put_bits(w, 24, 16, in.setpoints_sent);
  put_bits(w, 40, 12, in.setpoints_lost);
  put_bits(w, 52, 12, in.bus_errors);
  store_word(f, w);
  seal(f);
  return f;
}

Decoded<HeartbeatFields> decode_heartbeat(const CanFrame& f, std::uint32_t id) noexcept {
  if (auto problem = check_envelope(f, id, kClassicPayload, false)) return std::unexpected(*problem);
  const std::uint64_t w = payload_word(f);
  const auto state = get_bits(w, 12, 4);
  if (state > static_cast<std::uint64_t>(TrackerState::fault)) {
    return reject(DecodeProblem::raw_out_of_range, id, static_cast<int>(state), "state");
  }
  const auto faults = get_bits(w, 16, 8);
  if ((faults & ~std::uint64_t{fault::kKnown}) != 0) {
    return reject(DecodeProblem::raw_out_of_range, id, static_cast<int>(faults), "faults");
  }
  HeartbeatFields out;
  out.counter = static_cast<std::uint8_t>(get_bits(w, 8, 4));
  out.state = static_cast<TrackerState>(state);
  out.faults = static_cast<std::uint8_t>(faults);
  out.setpoints_sent = static_cast<std::uint16_t>(get_bits(w, 24, 16));
  out.setpoints_lost = static_cast<std::uint16_t>(get_bits(w, 40, 12));
  out.bus_errors = static_cast<std::uint16_t>(get_bits(w, 52, 12));
  return out;
}

CanFrame encode_robot_status(const RobotStatusFields& in, std::uint32_t id) noexcept {
  CanFrame f = frame_for(id, kClassicPayload, false);
  bool clamped = false;
  std::uint64_t w = 0;
  put_bits(w, 8, 4, in.counter);
  put_bits(w, 12, 4, static_cast<std::uint64_t>(in.state));
  put_bits(w, 16, kPositionBits, position_raw(in.board_x_mm, clamped));
  put_bits(w, 30, kPositionBits, position_raw(in.board_y_mm, clamped));
  put_bits(w, 44, 4, in.setpoint_counter);
  put_bits(w, 48, 4, in.flags);
  put_bits(w, 52, 6, in.throws);
  put_bits(w, 58, 6, in.catches);
  store_word(f, w);
  seal(f);
  return f;
}

Decoded<RobotStatusFields> decode_robot_status(const CanFrame& f, std::uint32_t id) noexcept {
  if (auto problem = check_envelope(f, id, kClassicPayload, false)) return std::unexpected(*problem);
  const std::uint64_t w = payload_word(f);
  const auto state = get_bits(w, 12, 4);
  if (state > static_cast<std::uint64_t>(RobotState::fault)) {
    return reject(DecodeProblem::raw_out_of_range, id, static_cast<int>(state), "state");
  }
  const auto flags = get_bits(w, 48, 4);
  if ((flags & 0x8U) != 0) return reject(DecodeProblem::raw_out_of_range, id, static_cast<int>(flags), "flags");
  const auto x = position_mm(w, 16);
  if (!x) return reject(DecodeProblem::raw_out_of_range, id, -8192, "board_x");
  const auto y = position_mm(w, 30);
  if (!y) return reject(DecodeProblem::raw_out_of_range, id, -8192, "board_y");
  RobotStatusFields out;
  out.counter = static_cast<std::uint8_t>(get_bits(w, 8, 4));
  out.state = static_cast<RobotState>(state);
  out.board_x_mm = *x;
  out.board_y_mm = *y;
  out.setpoint_counter = static_cast<std::uint8_t>(get_bits(w, 44, 4));
  out.flags = static_cast<std::uint8_t>(flags);
  out.throws = static_cast<std::uint8_t>(get_bits(w, 52, 6));
  out.catches = static_cast<std::uint8_t>(get_bits(w, 58, 6));
  return out;
}

CanFrame encode_sim_clock(const SimClockFields& in, std::uint32_t id) noexcept {
  CanFrame f = frame_for(id, kClassicPayload, false);
  std::int64_t t = in.scene_time_us;
  if (t > scale::kSceneTimeRawMax) t = scale::kSceneTimeRawMax;
  if (t < -scale::kSceneTimeRawMax) t = -scale::kSceneTimeRawMax;
  std::uint64_t w = 0;
  put_bits(w, 8, 4, in.counter);
  put_bits(w, 16, 40, static_cast<std::uint64_t>(t));
  put_bits(w, 56, 8, in.seed_low);
  store_word(f, w);
  seal(f);
  return f;
}

Decoded<SimClockFields> decode_sim_clock(const CanFrame& f, std::uint32_t id) noexcept {
  if (auto problem = check_envelope(f, id, kClassicPayload, false)) return std::unexpected(*problem);
  const std::uint64_t w = payload_word(f);
  if (get_bits(w, 12, 4) != 0) return reject(DecodeProblem::raw_out_of_range, id, static_cast<int>(get_bits(w, 12, 4)), "reserved");
  const std::int64_t t = sign_extend(get_bits(w, 16, 40), 40);
  if (t < -scale::kSceneTimeRawMax) return reject(DecodeProblem::raw_out_of_range, id, -1, "scene_time");
  SimClockFields out;
  out.counter = static_cast<std::uint8_t>(get_bits(w, 8, 4));
  out.scene_time_us = t;
  out.seed_low = static_cast<std::uint8_t>(get_bits(w, 56, 8));
  return out;
}

const char* tracker_state_name(TrackerState s) noexcept {
  switch (s) {
    case TrackerState::starting: return "starting";
    case TrackerState::idle: return "idle";
    case TrackerState::tracking: return "tracking";
    case TrackerState::fault: return "fault";
  }
  return "?";
}

const char* robot_state_name(RobotState s) noexcept {
  switch (s) {
    case RobotState::idle: return "idle";
    case RobotState::moving: return "moving";
    case RobotState::holding: return "holding";
    case RobotState::fault: return "fault";
  }
  return "?";
}

}  // namespace dartcatch::can
