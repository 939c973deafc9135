#include "dartcatch/drivers/trigger/trigger_source.hpp"

#include <cmath>
#include <string>

namespace dartcatch::trigger {

const char* to_string(TriggerSourceKind kind) {
  switch (kind) {
    case TriggerSourceKind::simulated: return "simulated";
    case TriggerSourceKind::gpio: return "gpio";
    case TriggerSourceKind::usb_controller: return "usb";
    case TriggerSourceKind::replay: return "replay";
  }
  return "?";
}

const char* to_string(TimestampQuality quality) {
  switch (quality) {
    case TimestampQuality::scheduled: return "scheduled";
    case TimestampQuality::device_mapped: return "device-mapped";
    case TimestampQuality::measured_edge: return "measured-edge";
  }
  return "?";
}

const char* to_string(TriggerState state) {
  switch (state) {
    case TriggerState::stopped: return "stopped";
    case TriggerState::running: return "running";
    case TriggerState::disconnected: return "disconnected";
    case TriggerState::failed: return "failed";
  }
  return "?";
}

Result<void> validate(const TriggerSettings& s) {
  if (!std::isfinite(s.rate_hz) || s.rate_hz <= 0.0)
    return fail("trigger: rate " + std::to_string(s.rate_hz) + " Hz must be a positive number");
  const double period_ns = 1e9 / s.rate_hz;
  if (period_ns < 1000.0) return fail("trigger: rate " + std::to_string(s.rate_hz) + " Hz is above 1 MHz");
  if (s.pulse_width_ns <= 0 || static_cast<double>(s.pulse_width_ns) >= period_ns)
    return fail("trigger: pulse width " + std::to_string(s.pulse_width_ns) + " ns must be > 0 and shorter than the period (" +
                std::to_string(static_cast<std::int64_t>(period_ns)) + " ns)");
  bool any = false;
  for (std::size_t i = 0; i < s.outputs.size(); ++i) {
    const TriggerOutput& o = s.outputs[i];
    if (!o.enabled) continue;
    any = true;
    const std::int64_t width = o.width_ns > 0 ? o.width_ns : s.pulse_width_ns;
    if (o.offset_ns < 0 || o.width_ns < 0 || static_cast<double>(o.offset_ns + width) >= period_ns)
      return fail("trigger: output " + std::to_string(i) + ": offset " + std::to_string(o.offset_ns) + " ns + width " +
                  std::to_string(width) + " ns must be >= 0 and end within the period (" +
                  std::to_string(static_cast<std::int64_t>(period_ns)) + " ns)");
  }
  if (!any) return fail("trigger: no output is enabled");
  return {};
}

}  // namespace dartcatch::trigger
