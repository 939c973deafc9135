#pragma once
// The record kept in the segment's seqlock block: what any process (viewer, profiler) may want
// to know "right now" without subscribing to frames.
#include <cstdint>
#include <type_traits>

namespace dartcatch::shm {

struct TrackSummary {
  std::uint32_t id = 0;
  std::uint32_t hypotheses = 0;
  float position_m[3] = {};
  float velocity_mps[3] = {};
};

struct Setpoint {
  std::uint64_t t_ns = 0;
  float board_x_m = 0, board_y_m = 0;
  std::uint32_t valid = 0;
  std::uint32_t reserved = 0;
};

struct LatestState {
  static constexpr int max_tracks = 8;
  std::uint64_t frame_sequence = 0;
  std::uint64_t t_ns = 0;
  std::uint32_t track_count = 0;
  std::uint32_t reserved = 0;
  TrackSummary tracks[max_tracks];
  Setpoint last_setpoint;
  std::uint64_t frames_processed = 0;
  std::uint64_t frames_dropped = 0;
};
static_assert(std::is_trivially_copyable_v<LatestState>);

}  // namespace dartcatch::shm
