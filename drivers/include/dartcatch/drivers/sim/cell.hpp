#pragma once
// The whole simulated cell over time: hardware trigger schedule (one trigger per frame to all
// cameras, with jitter), per-camera exposure delay, dropped/incomplete frames, and writing a
// complete recording with truth.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <vector>

#include "dartcatch/drivers/error.hpp"
#include "dartcatch/drivers/sim/scene.hpp"

namespace dartcatch::sim {

struct TriggerEvent {
  std::int64_t seq = 0;
  std::int64_t t_ns = 0;
};

// Triggers covering every throw from release to impact (plus a few frames of margin).
std::vector<TriggerEvent> trigger_schedule(const SceneConfig& config,
                                           const std::vector<Throw>& throws);

// Exposure start of camera `camera` for a trigger (delay plus a small deterministic jitter).
std::int64_t exposure_start_ns(const SceneConfig& config, int camera, const TriggerEvent& trigger);

using Progress = std::function<void(std::size_t done, std::size_t total)>;

// Renders the scene and writes DIR in the recording format (with truth.csv and impacts.csv).
Result<void> write_scene_recording(const std::filesystem::path& dir, const SceneConfig& config,
                                   const Progress& progress = {});

}  // namespace dartcatch::sim
