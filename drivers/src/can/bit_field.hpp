#pragma once
// Little-endian (Intel) bit fields in a CAN payload: signal bit i sits at payload bit
// start + i, payload bit n being bit n % 8 of byte n / 8 — how a DBC's "@1" signals read.
#include <cmath>
#include <cstdint>

#include "dartcatch/drivers/can/can_frame.hpp"

namespace dartcatch::can::detail {

inline std::uint64_t payload_word(const CanFrame& frame, int first_byte = 0) noexcept {
  std::uint64_t w = 0;
  for (int i = 0; i < 8; ++i) w |= std::uint64_t{frame.data[static_cast<std::size_t>(first_byte + i)]} << (8 * i);
  return w;
}

inline void store_word(CanFrame& frame, std::uint64_t w, int first_byte = 0) noexcept {
  for (int i = 0; i < 8; ++i) frame.data[static_cast<std::size_t>(first_byte + i)] = static_cast<std::uint8_t>(w >> (8 * i));
}

inline std::uint64_t get_bits(std::uint64_t w, int start, int length) noexcept {
  return (w >> start) & ((std::uint64_t{1} << length) - 1);
}

inline void put_bits(std::uint64_t& w, int start, int length, std::uint64_t raw) noexcept {
  const std::uint64_t mask = ((std::uint64_t{1} << length) - 1) << start;
  w = (w & ~mask) | ((raw << start) & mask);
}

inline std::int64_t sign_extend(std::uint64_t raw, int length) noexcept {
  const std::uint64_t sign = std::uint64_t{1} << (length - 1);
  return static_cast<std::int64_t>(raw ^ sign) - static_cast<std::int64_t>(sign);
}

// Rounds value / factor to the nearest raw step within [lo, hi]; a value outside (or NaN)
// becomes the nearest end (NaN: 0 if 0 is allowed, else lo) and sets `clamped`.
inline std::int64_t to_raw(double value, double factor, std::int64_t lo, std::int64_t hi, bool& clamped) noexcept {
  if (std::isnan(value)) {
    clamped = true;
    return lo <= 0 && 0 <= hi ? 0 : lo;
  }
  const double steps = value / factor;
  if (steps <= static_cast<double>(lo) - 0.5) {
    clamped = true;
    return lo;
  }
  if (steps >= static_cast<double>(hi) + 0.5) {
    clamped = true;
    return hi;
  }
  const auto raw = static_cast<std::int64_t>(std::llround(steps));
  return raw < lo ? lo : (raw > hi ? hi : raw);
}

}  // namespace dartcatch::can::detail
