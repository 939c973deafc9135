#pragma once
// Initialisation without a prior guess (Approach 2): under the ballistic model the position at
// time t_i is p + v·dt_i + (0, −g dt_i²/2, 0), dt_i = t_i − t_ref, so every camera view's two
// plane constraints are linear in the state (p, v) at t_ref. Three views at two or more times
// (6 rows) determine the state; more are solved by weighted least squares. On noise-free data
// the result is the exact state. Allocation-free.
#include <cstdint>
#include <optional>
#include <span>

#include "dartcatch/rt/estimator/ballistic_filter.hpp"
#include "dartcatch/rt/estimator/view_measurement.hpp"

namespace dartcatch::rt {

// Views spanning less time than this (e.g. the exposures of one trigger) give no start.
inline constexpr std::int64_t kMinViewSpanNs = 1'000'000;

struct InitialState {
  State6 x = State6::Zero();
  Cov6 p = Cov6::Zero();
  std::int64_t t_ns = 0;
};

// The state at t_ref_ns and its covariance. Two passes: the first weighs each view by its
// normalised-coordinate covariance alone (depth unknown), the second by view_noise() at the
// first pass's positions. The velocity covariance gets the process noise of the span, q·T/3
// per axis (as the two-point start). nullopt when the views do not determine the state (fewer
// than 6 independent rows, or all within kMinViewSpanNs) or the solution lies behind a camera.
std::optional<InitialState> initialise_from_views(std::span<const ViewMeasurement> views, std::int64_t t_ref_ns,
                                                  double floor_m, double q);

}  // namespace dartcatch::rt
