#include "dartcatch/drivers/can/setpoint_codec.hpp"

#include <cmath>

namespace dartcatch::can {

double sigma_radius_m(double xx, double xy, double yy) noexcept {
  const double mean = 0.5 * (xx + yy);
  const double spread = std::sqrt(0.25 * (xx - yy) * (xx - yy) + xy * xy);
  const double largest = mean + spread;
  // NaN stays NaN, so the encoder clamps and flags it.
  if (std::isnan(largest)) return largest;
  return largest > 0.0 ? std::sqrt(largest) : 0.0;
}

SetpointFields setpoint_fields(const setpoint::Setpoint& s, std::int64_t send_ns, std::uint8_t counter) noexcept {
  SetpointFields f;
  f.x_mm = s.x_m * 1e3;
  f.y_mm = s.y_m * 1e3;
  f.time_to_impact_ms = static_cast<double>(s.t_impact_ns - send_ns) * 1e-6;
  f.sigma_mm = sigma_radius_m(s.cov_xx, s.cov_xy, s.cov_yy) * 1e3;
  f.track = static_cast<std::uint8_t>(s.track_id & 0x0FU);
  f.counter = static_cast<std::uint8_t>(counter & 0x0FU);
  f.trigger_sequence = static_cast<std::uint32_t>(s.trigger_sequence);
  f.track_id = static_cast<std::uint16_t>(s.track_id);
  f.sequence = static_cast<std::uint16_t>(s.sequence);
  return f;
}

setpoint::Setpoint setpoint_from_fields(const SetpointFields& f, std::int64_t received_ns) noexcept {
  setpoint::Setpoint s;
  s.sequence = f.extended ? f.sequence : f.counter;
  s.track_id = f.extended ? f.track_id : f.track;
  s.trigger_sequence = f.extended ? f.trigger_sequence : 0;
  s.made_ns = received_ns;
  s.trigger_ns = 0;
  s.t_impact_ns = received_ns + static_cast<std::int64_t>(std::llround(f.time_to_impact_ms * 1e6));
  s.x_m = f.x_mm * 1e-3;
  s.y_m = f.y_mm * 1e-3;
  const double var = (f.sigma_mm * 1e-3) * (f.sigma_mm * 1e-3);
  s.cov_xx = var;
  s.cov_yy = var;
  s.cov_xy = 0.0;
  return s;
}

}  // namespace dartcatch::can
