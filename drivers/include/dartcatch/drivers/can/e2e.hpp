#pragma once
// End-to-end protection in the spirit of AUTOSAR E2E profile 1: every message carries an
// 8-bit CRC and a 4-bit alive counter. The CRC (SAE J1850: polynomial 0x1D, start 0xFF, final
// XOR 0xFF) covers the CAN identifier first (the "data ID", so a frame on a wrong identifier
// fails) and then every payload byte after the CRC byte (byte 0).
#include <cstdint>
#include <span>

namespace dartcatch::can {

// Plain CRC-8 SAE J1850 of `bytes` (check value of "123456789": 0x4B).
std::uint8_t crc8_sae_j1850(std::span<const std::uint8_t> bytes) noexcept;

std::uint8_t e2e_crc8(std::uint32_t can_id, std::span<const std::uint8_t> payload_after_crc) noexcept;

// Receiver side of the alive counter: what the counter of a new message says about the ones
// before it.
enum class CounterVerdict { first, next, repeated, skipped };

class AliveCounterCheck {
 public:
  // `counter` is 0..15. `lost` (when not null) receives how many messages are missing between
  // the previous and this one (0 for first/next/repeated).
  CounterVerdict check(std::uint8_t counter, int* lost = nullptr) noexcept;
  void reset() noexcept { have_ = false; }

 private:
  bool have_ = false;
  std::uint8_t last_ = 0;
};

}  // namespace dartcatch::can
