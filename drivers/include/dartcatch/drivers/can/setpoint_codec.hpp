#pragma once
// Between the tracker's Setpoint (world metres, host times, covariance) and the setpoint
// message's fields (mm, time to impact, a 1-sigma radius).
#include <cstdint>

#include "dartcatch/drivers/can/protocol.hpp"
#include "dartcatch/drivers/setpoint/setpoint.hpp"

namespace dartcatch::can {

// `send_ns` is when the frame is handed to the controller (host CLOCK_MONOTONIC).
SetpointFields setpoint_fields(const setpoint::Setpoint& setpoint, std::int64_t send_ns, std::uint8_t counter) noexcept;

// The robot's view of a received setpoint: times on the receiver's clock, from its receive time.
setpoint::Setpoint setpoint_from_fields(const SetpointFields& fields, std::int64_t received_ns) noexcept;

// Square root of the larger eigenvalue of [[xx, xy], [xy, yy]] (m² -> m); 0 for a degenerate one.
double sigma_radius_m(double cov_xx, double cov_xy, double cov_yy) noexcept;

}  // namespace dartcatch::can
