#include "dartcatch/drivers/sim/trigger_clock.hpp"

#include <algorithm>
#include <cmath>

#include "sim/random.hpp"

namespace dartcatch::sim {

TriggerClock::TriggerClock(const SceneConfig& scene, std::int64_t epoch_ns, std::int64_t first_trigger_scene_ns)
    : seed_(scene.seed),
      jitter_sigma_ns_(std::max(scene.trigger_jitter_ns, 0.0)),
      epoch_ns_(epoch_ns),
      first_ns_(first_trigger_scene_ns),
      // A non-positive rate has no period; one trigger a second keeps the clock well defined.
      period_ns_(scene.fps > 0.0 ? std::max<std::int64_t>(1, std::llround(1e9 / scene.fps)) : 1'000'000'000) {}

std::int64_t TriggerClock::trigger_ns(std::int64_t sequence) const {
  // Same stream and key as trigger_schedule (cell.cpp), so a live run and a recording of the
  // same seed jitter alike.
  const double jitter = jitter_sigma_ns_ * detail::normal_from_key(detail::hash_key(
                                               {seed_, detail::tag(detail::Stream::triggers),
                                                static_cast<std::uint64_t>(sequence)}));
  // |jitter| < period/4 keeps consecutive triggers at least half a period apart: strictly
  // increasing whatever sigma is configured.
  const double bound = static_cast<double>(period_ns_) / 4.0 - 1.0;
  const auto clamped = static_cast<std::int64_t>(std::llround(std::clamp(jitter, -std::max(bound, 0.0), std::max(bound, 0.0))));
  return epoch_ns_ + first_ns_ + sequence * period_ns_ + clamped;
}

}  // namespace dartcatch::sim
