#pragma once
// The cell's hardware trigger line, simulated: one pulse per frame to every camera at a fixed
// rate with a little jitter, as a pure function of the sequence number, so every simulated
// camera (and whoever timestamps the triggers) agrees on it without talking to the others.
#include <cstdint>

#include "dartcatch/drivers/sim/scene.hpp"

namespace dartcatch::sim {

class TriggerClock {
 public:
  // Scene time 0 is host CLOCK_MONOTONIC `epoch_ns`; trigger 0 is at scene time
  // `first_trigger_scene_ns`; the period is 1 / scene.fps; the jitter (scene.trigger_jitter_ns,
  // sigma) is deterministic from scene.seed and the sequence.
  TriggerClock(const SceneConfig& scene, std::int64_t epoch_ns, std::int64_t first_trigger_scene_ns = 0);

  std::int64_t period_ns() const { return period_ns_; }
  std::int64_t epoch_ns() const { return epoch_ns_; }
  // Host time of trigger `sequence` (>= 0).
  std::int64_t trigger_ns(std::int64_t sequence) const;
  // Host time -> scene time (what the renderer's throws are timed in).
  std::int64_t scene_ns(std::int64_t host_ns) const { return host_ns - epoch_ns_; }
  std::int64_t host_ns(std::int64_t scene_ns) const { return scene_ns + epoch_ns_; }

 private:
  std::uint64_t seed_;
  double jitter_sigma_ns_;
  std::int64_t epoch_ns_, first_ns_, period_ns_;
};

}  // namespace dartcatch::sim
