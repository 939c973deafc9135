#pragma once
// A camera's counters into its shm segment's CameraStreamCounters and back: the pipeline's
// capture thread writes (one writer, relaxed stores: each field is a monotonic counter on its
// own), any process reads (the pipeline's summary, `dartcatch latency` through shm::Observer).
#include <atomic>

#include "dartcatch/drivers/camera/camera.hpp"
#include "dartcatch/shm/segment_layout.hpp"

namespace dartcatch::shm {

inline void store_stream_counters(const camera::CameraCounters& c, std::uint64_t now_ns, CameraStreamCounters& to) noexcept {
  constexpr auto relaxed = std::memory_order_relaxed;
  to.frames.store(c.frames, relaxed);
  to.incomplete.store(c.incomplete, relaxed);
  to.incomplete_missing_packets.store(c.incomplete_missing_packets, relaxed);
  to.incomplete_timeouts.store(c.incomplete_timeouts, relaxed);
  to.underruns.store(c.underruns, relaxed);
  to.sensor_drops.store(c.sensor_drops, relaxed);
  to.missing_packets.store(c.missing_packets, relaxed);
  to.resent_packets.store(c.resent_packets, relaxed);
  to.underrun_packets.store(c.underrun_packets, relaxed);
  to.window_changes.store(c.window_changes, relaxed);
  to.control_lost.store(c.control_lost, relaxed);
  to.reconnects.store(c.reconnects, relaxed);
  to.updated_ns.store(now_ns, relaxed);
}

inline camera::CameraCounters load_stream_counters(const CameraStreamCounters& from) noexcept {
  constexpr auto relaxed = std::memory_order_relaxed;
  camera::CameraCounters c;
  c.frames = from.frames.load(relaxed);
  c.incomplete = from.incomplete.load(relaxed);
  c.incomplete_missing_packets = from.incomplete_missing_packets.load(relaxed);
  c.incomplete_timeouts = from.incomplete_timeouts.load(relaxed);
  c.underruns = from.underruns.load(relaxed);
  c.sensor_drops = from.sensor_drops.load(relaxed);
  c.missing_packets = from.missing_packets.load(relaxed);
  c.resent_packets = from.resent_packets.load(relaxed);
  c.underrun_packets = from.underrun_packets.load(relaxed);
  c.window_changes = from.window_changes.load(relaxed);
  c.control_lost = from.control_lost.load(relaxed);
  c.reconnects = from.reconnects.load(relaxed);
  return c;
}

}  // namespace dartcatch::shm
