#pragma once
// What the tracker tells the robot: where the dart will hit the board plane and when.
#include <cstdint>

namespace dartcatch::setpoint {

struct Setpoint {
  std::uint32_t sequence = 0;          // counts setpoints handed to the sink (wraps)
  std::uint32_t track_id = 0;
  std::int64_t trigger_sequence = 0;   // the newest frame the estimate used
  std::int64_t trigger_ns = 0;         // host time of that frame's trigger (latency accounting)
  std::int64_t made_ns = 0;            // host CLOCK_MONOTONIC when handed to the sink
  std::int64_t t_impact_ns = 0;        // predicted time the tip reaches the board plane (host)
  double x_m = 0.0, y_m = 0.0;         // predicted hit point on the board plane (world frame)
  double cov_xx = 0.0, cov_xy = 0.0, cov_yy = 0.0;  // its covariance, m²
};

}  // namespace dartcatch::setpoint
