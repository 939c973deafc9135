#pragma once
// From a trigger's track predictions to the one setpoint the robot is sent: the live tracker
// thread and the offline replay (tools/replay_engine) both form setpoints here, so an offline
// replay of a live run can be compared with it setpoint for setpoint.
#include <cstdint>
#include <optional>
#include <span>

#include "dartcatch/drivers/setpoint/setpoint.hpp"
#include "dartcatch/rt/estimator/trajectory_manager.hpp"

namespace dartcatch::rt {

// The prediction of the track with the most measurements (the first of equals, in the
// tracker's order); null when there is none.
const TrackPrediction* best_prediction(std::span<const TrackPrediction> predictions) noexcept;

// The setpoint for trigger `trigger_sequence` (host time `trigger_ns`), numbered `sequence`;
// nullopt without predictions. made_ns is left 0: the caller stamps the hand-off.
std::optional<setpoint::Setpoint> form_setpoint(std::span<const TrackPrediction> predictions,
                                                std::int64_t trigger_sequence, std::int64_t trigger_ns,
                                                std::uint32_t sequence) noexcept;

}  // namespace dartcatch::rt
