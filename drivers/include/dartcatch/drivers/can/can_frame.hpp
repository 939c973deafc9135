#pragma once
// A CAN frame as the protocol code sees it, independent of any operating system's headers, so
// encoding and decoding are portable and testable on hosts without SocketCAN.
#include <array>
#include <cstdint>

namespace dartcatch::can {

inline constexpr std::uint32_t kMaxStandardId = 0x7FF;  // 11-bit identifiers only
inline constexpr std::uint8_t kClassicPayload = 8;
inline constexpr std::uint8_t kFdPayload = 64;

struct CanFrame {
  std::uint32_t id = 0;   // 11-bit standard identifier
  std::uint8_t len = 0;   // payload bytes: 0..8 classic, 0..64 FD
  bool fd = false;        // CAN FD frame (bit-rate switch is the interface's business)
  std::array<std::uint8_t, kFdPayload> data{};
};

}  // namespace dartcatch::can
