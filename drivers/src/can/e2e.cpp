#include "dartcatch/drivers/can/e2e.hpp"

namespace dartcatch::can {

namespace {
constexpr std::uint8_t kPolynomial = 0x1D;

std::uint8_t crc_step(std::uint8_t crc, std::uint8_t byte) noexcept {
  crc ^= byte;
  for (int bit = 0; bit < 8; ++bit) {
    crc = (crc & 0x80U) != 0 ? static_cast<std::uint8_t>((crc << 1) ^ kPolynomial) : static_cast<std::uint8_t>(crc << 1);
  }
  return crc;
}
}  // namespace

std::uint8_t crc8_sae_j1850(std::span<const std::uint8_t> bytes) noexcept {
  std::uint8_t crc = 0xFF;
  for (const std::uint8_t b : bytes) crc = crc_step(crc, b);
  return static_cast<std::uint8_t>(crc ^ 0xFFU);
}

std::uint8_t e2e_crc8(std::uint32_t can_id, std::span<const std::uint8_t> payload_after_crc) noexcept {
  std::uint8_t crc = 0xFF;
  crc = crc_step(crc, static_cast<std::uint8_t>(can_id & 0xFFU));
  crc = crc_step(crc, static_cast<std::uint8_t>((can_id >> 8) & 0xFFU));
  for (const std::uint8_t b : payload_after_crc) crc = crc_step(crc, b);
  return static_cast<std::uint8_t>(crc ^ 0xFFU);
}

CounterVerdict AliveCounterCheck::check(std::uint8_t counter, int* lost) noexcept {
  if (lost != nullptr) *lost = 0;
  counter &= 0x0FU;
  if (!have_) {
    have_ = true;
    last_ = counter;
    return CounterVerdict::first;
  }
  const int step = (counter - last_ + 16) % 16;
  last_ = counter;
  if (step == 0) return CounterVerdict::repeated;
  if (step == 1) return CounterVerdict::next;
  if (lost != nullptr) *lost = step - 1;
  return CounterVerdict::skipped;
}

}  // namespace dartcatch::can
