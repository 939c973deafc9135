#pragma once
// Camera timestamps to host CLOCK_MONOTONIC, and frames to trigger sequences. A camera stamps
// each frame with its own clock (GigE Vision: ticks of its timestamp counter; the offset to the
// host is unknown and drifts by ppm). Two bounds pin the offset down without any extra traffic:
//  - upper: a frame arrives after it was exposed, so offset <= arrival - camera time;
//  - lower (with a trigger timeline): it was exposed after its trigger, so
//    offset >= trigger time - camera time.
// The lower bound is tight (exposure starts µs after the trigger), the upper one is loose by
// the transfer time; the mapper tracks the largest lower bound (the smallest upper one until a
// trigger is known), letting both relax at the worst clock drift so a drifting camera is
// followed. Pure logic, single-threaded (the camera's delivery thread); no allocation.
#include <cstdint>

#include "dartcatch/drivers/camera/trigger_timeline.hpp"

namespace dartcatch::camera {

struct MappedFrame {
  std::int64_t trigger_sequence = 0;
  std::int64_t trigger_ns = 0;         // host time of that trigger (the exposure start without a timeline)
  std::int64_t exposure_start_ns = 0;  // host time
  // With a timeline: the trigger is pinned by the tight bound. Before that (the first frames
  // after a start, while the upper bound settles) a slow transfer could name the wrong
  // trigger, so such a frame must not be paired.
  bool certain = true;
};

class TimestampMapper {
 public:
  // `timeline` may be null (free-running camera): sequences then count frames by frame id.
  // `max_drift_ppm` bounds how fast the camera clock may walk away from the host's.
  explicit TimestampMapper(const TriggerTimeline* timeline = nullptr, double max_drift_ppm = 50.0);

  void reset();  // a new connection: the camera's clock may have restarted

  // A frame stamped `camera_ns` (camera clock, in ns) that was complete on the host at
  // `arrival_ns`; `frame_id` is the camera's block id (used without a timeline).
  MappedFrame map(std::int64_t camera_ns, std::int64_t arrival_ns, std::uint64_t frame_id);
  // A camera whose clock is synchronised to a host clock (PTP-locked cameras with the host
  // disciplined to the same grandmaster; the simulated GigE camera): `host_offset_ns` is that
  // host clock's offset to CLOCK_MONOTONIC, read when the frame arrived. The frame is placed by
  // its own timestamp alone, so a late delivery cannot give it a neighbouring trigger, and it
  // is certain from the first frame (nothing to settle).
  MappedFrame map_synchronised(std::int64_t camera_ns, std::int64_t host_offset_ns, std::int64_t arrival_ns);
  // A frame without a usable timestamp (leader lost): placed by its arrival and the transfer
  // time seen on the last good frame.
  MappedFrame map_by_arrival(std::int64_t arrival_ns);

  bool locked() const { return have_lower_; }     // offset from triggers (tight)
  std::int64_t offset_ns() const { return have_lower_ ? lower_ : upper_; }

 private:
  std::int64_t relax(std::int64_t camera_ns) const;  // drift allowance since the last update

  const TriggerTimeline* timeline_;
  double max_drift_;
  bool have_upper_ = false, have_lower_ = false;
  std::int64_t upper_ = 0, lower_ = 0;
  std::int64_t last_camera_ns_ = 0;
  std::int64_t last_latency_ns_ = 0;  // arrival - exposure start of the last good frame
  std::int64_t last_sequence_ = -1;
  std::uint64_t last_frame_id_ = 0;
  bool have_frame_id_ = false;
  int frames_seen_ = 0;  // the upper bound settles over the first frames before it picks triggers
};

}  // namespace dartcatch::camera
