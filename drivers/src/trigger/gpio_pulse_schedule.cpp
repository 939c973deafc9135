#include "dartcatch/drivers/trigger/gpio_pulse_schedule.hpp"

#include <algorithm>
#include <cmath>

namespace dartcatch::trigger {

GpioPulseSchedule::GpioPulseSchedule(double rate_hz, std::int64_t width_ns, std::int64_t offset_ns, std::int64_t origin_ns)
    : period_exact_ns_(1e9 / rate_hz), period_ns_(std::llround(period_exact_ns_)), half_period_ns_(period_ns_ / 2),
      width_ns_(width_ns), min_low_ns_(std::max<std::int64_t>((period_ns_ - width_ns) / 2, 0)),
      first_rise_ns_(origin_ns + offset_ns) {}

std::int64_t GpioPulseSchedule::rise_ns(std::uint64_t slot) const {
  return first_rise_ns_ + std::llround(static_cast<double>(slot) * period_exact_ns_);
}

GpioPulseSchedule::Next GpioPulseSchedule::next(std::uint64_t first, std::int64_t now_ns, std::int64_t last_fall_ns) const {
  std::uint64_t slot = first;
  if (now_ns - rise_ns(slot) >= period_ns_) {
    // Jump straight to the slot that is less than a period behind, however long the stall was.
    const double behind = static_cast<double>(now_ns - first_rise_ns_) / period_exact_ns_;
    slot = std::max<std::uint64_t>(slot, static_cast<std::uint64_t>(std::floor(behind)));
    while (now_ns - rise_ns(slot) >= period_ns_) ++slot;
  }
  const std::int64_t wake = std::max(rise_ns(slot), last_fall_ns + min_low_ns_);
  return Next{slot, slot - first, wake};
}

}  // namespace dartcatch::trigger
