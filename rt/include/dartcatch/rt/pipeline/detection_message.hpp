#pragma once
// What a detector worker hands the tracker for one camera frame: its candidates and the times
// the frame went through, by value (a few hundred bytes), so the frame's pool slot is released
// as soon as the detector is done with it.
#include <array>
#include <cstdint>

#include "dartcatch/drivers/sensor_window.hpp"
#include "dartcatch/rt/detector/candidate.hpp"

namespace dartcatch::rt {

inline constexpr int kMaxCandidatesPerFrame = 8;

struct FrameTimes {
  std::int64_t trigger_ns = 0;
  std::int64_t exposure_start_ns = 0;
  std::int64_t frame_complete_ns = 0;  // the camera had the last byte in memory
  std::int64_t captured_ns = 0;        // a detector worker took it from the ring
  std::int64_t detection_done_ns = 0;
};

struct DetectionMessage {
  std::int64_t trigger_sequence = 0;
  int camera = 0;
  bool usable = false;      // complete frame, detector ran
  bool incomplete = false;  // the camera reported missing data: not used
  std::int64_t exposure_ns = 0;
  SensorWindow window;      // what the camera read
  std::uint32_t pixels = 0; // pixels the detector processed
  FrameTimes times;
  int candidate_count = 0;
  std::array<Candidate, kMaxCandidatesPerFrame> candidates{};
};

}  // namespace dartcatch::rt
