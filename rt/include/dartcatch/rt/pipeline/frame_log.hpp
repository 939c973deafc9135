#pragma once
// What the tracker saw of each camera frame, in the order it saw it: per processed trigger one
// entry per camera (used, incomplete, missing) and one for each frame that came after its
// trigger was processed (late). With the setpoints the sink was offered, it is what an offline
// replay of the same run needs (tools/live_replay.hpp). Capacity fixed at construction; the
// tracker thread appends without allocating, an entry beyond the capacity is counted, never
// silently lost. Read it once the pipeline has stopped (the tracker thread's join orders it).
// Frames dropped with a trigger the pairing could not hold are not processed and not logged
// (PipelineCounters::frames_pairing_overflow counts them).
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "dartcatch/drivers/sensor_window.hpp"

namespace dartcatch::rt {

enum class FrameUse : std::uint8_t {
  used,        // complete, the detector ran, its candidates went to the tracker
  incomplete,  // arrived but not usable (the camera reported missing data)
  missing,     // no frame of this camera for a processed trigger (dropped, lost, or late)
  late,        // arrived after its trigger was processed: dropped (its trigger's entry says missing)
};
const char* to_string(FrameUse use);

struct FrameLogEntry {
  std::int64_t trigger_sequence = 0;
  std::int64_t trigger_ns = 0;         // the trigger's host time as the tracker stepped on it
  std::int64_t exposure_start_ns = 0;  // the camera's (host); 0 when missing
  // Trigger source's time for this pulse minus the cameras' (docs/trigger.md): the tracker's
  // measurement time is exposure_start_ns + time_shift_ns + exposure_ns / 2.
  std::int64_t time_shift_ns = 0;
  std::int64_t exposure_ns = 0;        // as the pipeline read it (µs resolution)
  SensorWindow window;                 // what the camera read
  int camera = 0;
  FrameUse use = FrameUse::missing;
};

class FrameLog {
 public:
  explicit FrameLog(std::size_t capacity) : entries_(capacity) {}

  // Tracker thread: false (and counted) when full.
  bool append(const FrameLogEntry& entry) noexcept {
    if (count_ == entries_.size()) {
      ++overflowed_;
      return false;
    }
    entries_[count_++] = entry;
    return true;
  }
  std::span<const FrameLogEntry> entries() const { return {entries_.data(), count_}; }
  std::uint64_t overflowed() const { return overflowed_; }
  std::size_t capacity() const { return entries_.size(); }

 private:
  std::vector<FrameLogEntry> entries_;  // sized (and its pages touched) at construction
  std::size_t count_ = 0;
  std::uint64_t overflowed_ = 0;
};

}  // namespace dartcatch::rt
