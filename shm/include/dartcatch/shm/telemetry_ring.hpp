#pragma once
// The tracker's per-trigger stage timestamps and their ring in the segment (one writer: the
// tracker thread; readers: the latency profiler, maybe in another process).
#include <cstdint>
#include <type_traits>

#include "dartcatch/shm/overwrite_ring.hpp"

namespace dartcatch::shm {

enum class Stage : std::uint8_t {
  trigger, exposure, frame_complete, detection_done, tracker_done, setpoint_sent, count
};

// What else the profiler needs to know about a trigger (StageTimestamps::flags).
enum StageFlag : std::uint32_t {
  stage_flag_windowed = 1u << 0,    // every present camera read an ROI window, not the full frame
  stage_flag_setpoint = 1u << 1,    // a setpoint was handed to the sink (t_ns[setpoint_sent] is set)
  stage_flag_unusable = 1u << 2,    // a present frame was incomplete (not run through the detector)
};

// One processed trigger, written by the tracker (times: CLOCK_MONOTONIC ns, 0 = not reached).
struct StageTimestamps {
  std::uint64_t frame_sequence = 0;  // the trigger sequence
  std::uint64_t t_ns[static_cast<int>(Stage::count)] = {};
  std::uint32_t cameras_present = 0;  // bit c: camera c's frame took part
  std::uint32_t flags = 0;            // StageFlag bits
};
static_assert(std::is_trivially_copyable_v<StageTimestamps>);

using TelemetryRing = OverwriteRing<StageTimestamps>;

}  // namespace dartcatch::shm
