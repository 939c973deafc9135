#include "dartcatch/rt/pipeline/setpoint_formation.hpp"

namespace dartcatch::rt {

const TrackPrediction* best_prediction(std::span<const TrackPrediction> predictions) noexcept {
  const TrackPrediction* best = nullptr;
  for (const TrackPrediction& p : predictions) {
    if (best == nullptr || p.measurements > best->measurements) best = &p;
  }
  return best;
}

std::optional<setpoint::Setpoint> form_setpoint(std::span<const TrackPrediction> predictions,
                                                std::int64_t trigger_sequence, std::int64_t trigger_ns,
                                                std::uint32_t sequence) noexcept {
  const TrackPrediction* best = best_prediction(predictions);
  if (best == nullptr) return std::nullopt;
  setpoint::Setpoint sp;
  sp.sequence = sequence;
  sp.track_id = static_cast<std::uint32_t>(best->track_id);
  sp.trigger_sequence = trigger_sequence;
  sp.trigger_ns = trigger_ns;
  sp.t_impact_ns = best->hit.t_impact_ns;
  sp.x_m = best->hit.xy.x();
  sp.y_m = best->hit.xy.y();
  sp.cov_xx = best->hit.covariance(0, 0);
  sp.cov_xy = best->hit.covariance(0, 1);
  sp.cov_yy = best->hit.covariance(1, 1);
  return sp;
}

}  // namespace dartcatch::rt
