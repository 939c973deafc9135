#pragma once
// The dartcatch CAN protocol (docs/can-protocol.md, deploy/dartcatch.dbc): hit-point setpoints
// and a heartbeat from the appliance, a status/acknowledge message from the robot, and a clock
// message that only the simulated cell sends. Every message is 8 bytes, little-endian (Intel)
// bit order, byte 0 an E2E CRC-8 and bits 8..11 an alive counter (e2e.hpp). In CAN FD mode
// the setpoint is a 16-byte FD frame: the same first 8 bytes plus an extension.
//
// Values out of a field's range are clamped to the nearest end and flagged, never wrapped.
// Decoding checks the length, the CRC and every field's raw range and names what is wrong;
// it never allocates (the appliance's receive path uses it).
#include <cstdint>
#include <expected>
#include <string>

#include "dartcatch/drivers/can/can_frame.hpp"

namespace dartcatch::can {

struct ProtocolIds {
  std::uint32_t setpoint = 0x120;      // appliance -> robot, on every tracker update
  std::uint32_t heartbeat = 0x121;     // appliance -> robot, periodic
  std::uint32_t robot_status = 0x140;  // robot -> appliance, periodic
  std::uint32_t sim_clock = 0x1F0;     // simulated cell only: scene clock for the robot simulator
};

// Scaling of every field: physical = raw * factor (DBC factors, offset 0).
namespace scale {
inline constexpr double kPositionMm = 0.1;     // x, y: signed 14 bit -> ±819.1 mm
inline constexpr std::int32_t kPositionRawMax = 8191;  // -8192 is never sent (rejected)
inline constexpr double kTimeToImpactMs = 0.25;  // unsigned 12 bit -> 0..1023.75 ms
inline constexpr std::uint32_t kTimeToImpactRawMax = 4095;
inline constexpr double kSigmaMm = 0.5;         // unsigned 6 bit -> 0..31.5 mm
inline constexpr std::uint32_t kSigmaRawMax = 63;
inline constexpr std::int64_t kSceneTimeRawMax = (std::int64_t{1} << 39) - 1;  // µs, signed 40 bit
}  // namespace scale

inline constexpr std::uint8_t kSetpointFdPayload = 16;

// Hit-point setpoint. x, y on the board plane (world frame, mm); time to impact counted from
// the moment the frame is handed to the CAN controller (the receiver adds it to its receive
// time, so the two ends need no common clock); sigma = 1-sigma radius of the hit uncertainty
// (square root of the larger eigenvalue of the 2x2 covariance).
struct SetpointFields {
  double x_mm = 0.0, y_mm = 0.0;
  double time_to_impact_ms = 0.0;
  double sigma_mm = 0.0;
  std::uint8_t track = 0;    // track id modulo 16: a new number means a new dart
  std::uint8_t counter = 0;  // alive counter 0..15
  bool position_clamped = false;  // x or y was outside ±819.1 mm (or not a number)
  bool timing_clamped = false;    // time to impact or sigma was outside its range
  // CAN FD extension (bytes 8..15): present on 16-byte FD frames.
  bool extended = false;
  std::uint32_t trigger_sequence = 0;  // low 32 bits of the newest frame's trigger sequence
  std::uint16_t track_id = 0;          // low 16 bits of the full track id
  std::uint16_t sequence = 0;          // low 16 bits of the setpoint sequence
};

enum class TrackerState : std::uint8_t { starting = 0, idle = 1, tracking = 2, fault = 3 };

namespace fault {
inline constexpr std::uint8_t kLinkDown = 1U << 0;      // sends fail: interface down or missing
inline constexpr std::uint8_t kBusOff = 1U << 1;        // the controller reported bus-off
inline constexpr std::uint8_t kErrorPassive = 1U << 2;  // error-passive / warning level reached
inline constexpr std::uint8_t kRobotSilent = 1U << 3;   // no valid robot status within the timeout
inline constexpr std::uint8_t kRobotFault = 1U << 4;    // the robot reports its fault state
inline constexpr std::uint8_t kTxOverrun = 1U << 5;     // a setpoint was replaced before it left
inline constexpr std::uint8_t kKnown = 0x3F;
}  // namespace fault

struct HeartbeatFields {
  std::uint8_t counter = 0;
  TrackerState state = TrackerState::starting;
  std::uint8_t faults = 0;              // fault:: bits
  std::uint16_t setpoints_sent = 0;     // modulo 2^16
  std::uint16_t setpoints_lost = 0;     // replaced or refused, modulo 2^12
  std::uint16_t bus_errors = 0;         // error frames seen, modulo 2^12
};

enum class RobotState : std::uint8_t { idle = 0, moving = 1, holding = 2, fault = 3 };

namespace robot_flag {
inline constexpr std::uint8_t kSetpointRejected = 1U << 0;  // a setpoint failed its CRC or length
inline constexpr std::uint8_t kSetpointSkipped = 1U << 1;   // the alive counter skipped
inline constexpr std::uint8_t kTargetLimited = 1U << 2;     // the target was outside the reach
}  // namespace robot_flag

struct RobotStatusFields {
  std::uint8_t counter = 0;
  RobotState state = RobotState::idle;
  double board_x_mm = 0.0, board_y_mm = 0.0;  // board centre (clamped like setpoints)
  std::uint8_t setpoint_counter = 0;  // alive counter of the newest setpoint received (the ack)
  std::uint8_t flags = 0;             // robot_flag:: bits
  std::uint8_t throws = 0;            // throws that reached the board, modulo 64
  std::uint8_t catches = 0;           // of them caught, modulo 64
  bool position_clamped = false;      // out-of-range board position (encode side)
};

struct SimClockFields {
  std::uint8_t counter = 0;
  std::int64_t scene_time_us = 0;  // scene time when the frame was handed to the controller
  std::uint8_t seed_low = 0;       // low 8 bits of the scene seed: both ends simulate one scene
};

enum class DecodeProblem {
  wrong_id,
  wrong_length,
  wrong_format,  // classic where FD was expected or the other way round
  bad_crc,
  raw_out_of_range,
};

struct DecodeError {
  DecodeProblem problem = DecodeProblem::wrong_id;
  std::uint32_t id = 0;
  int detail = 0;             // the length, the raw value, ...
  const char* field = "";     // the field whose raw value is out of range
};

// "0x120: bad CRC", "0x140: length 7, expected 8", "0x120: field x raw -8192 out of range"
std::string describe(const DecodeError& error);

template <class T>
using Decoded = std::expected<T, DecodeError>;

// `fd`: send the setpoint as a 16-byte FD frame with the extension.
CanFrame encode_setpoint(const SetpointFields& fields, std::uint32_t id, bool fd = false) noexcept;
Decoded<SetpointFields> decode_setpoint(const CanFrame& frame, std::uint32_t id) noexcept;

CanFrame encode_heartbeat(const HeartbeatFields& fields, std::uint32_t id) noexcept;
Decoded<HeartbeatFields> decode_heartbeat(const CanFrame& frame, std::uint32_t id) noexcept;

CanFrame encode_robot_status(const RobotStatusFields& fields, std::uint32_t id) noexcept;
Decoded<RobotStatusFields> decode_robot_status(const CanFrame& frame, std::uint32_t id) noexcept;

CanFrame encode_sim_clock(const SimClockFields& fields, std::uint32_t id) noexcept;
Decoded<SimClockFields> decode_sim_clock(const CanFrame& frame, std::uint32_t id) noexcept;

const char* tracker_state_name(TrackerState state) noexcept;
const char* robot_state_name(RobotState state) noexcept;

}  // namespace dartcatch::can
