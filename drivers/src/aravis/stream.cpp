// Aravis's stream thread: each finished buffer becomes a CapturedFrame (status, window the
// camera reports it read, trigger sequence and host times from the camera's timestamp) and is
// handed over at once. Hot path: no allocation, no lock of ours, no exception.
#include <algorithm>

#include "aravis/camera_state.hpp"

namespace dartcatch::aravis {

namespace {

// The timestamp is zeroed before each push and only a leader sets it, so a stale value from
// the buffer's previous frame is never taken for this one's.
bool has_leader(ArvBuffer* b) { return arv_buffer_get_timestamp(b) != 0; }

bool has_image_leader(ArvBuffer* b) {
  if (!has_leader(b)) return false;
  // A frame closed by frame-retention may lack its image part: its window is the one applied.
  if (arv_buffer_get_status(b) == ARV_BUFFER_STATUS_TIMEOUT) return false;
  const ArvBufferPayloadType type = arv_buffer_get_payload_type(b);
  return (type == ARV_BUFFER_PAYLOAD_TYPE_IMAGE || type == ARV_BUFFER_PAYLOAD_TYPE_EXTENDED_CHUNK_DATA) &&
         arv_buffer_get_n_parts(b) > 0;
}

}  // namespace

void AravisCamera::State::on_buffer_done(ArvBuffer*) {
  while (ArvBuffer* b = arv_stream_try_pop_buffer(stream)) {
    const auto id = static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(arv_buffer_get_user_data(b)));
    g_object_unref(b);  // the stream's reference; ours (the slot's) stays
    if (id >= config.max_buffers) continue;
    detail::BufferSlot& slot = slots[id];
    const ArvBufferStatus status = arv_buffer_get_status(b);
    if (status == ARV_BUFFER_STATUS_ABORTED || status == ARV_BUFFER_STATUS_CLEARED) {
      // Acquisition stopped under it (a size change): not a frame; straight back in.
      discarded.fetch_add(1, std::memory_order_relaxed);
      slot.where.store(detail::kParked, std::memory_order_release);
      if (stream_open.load()) push_slot(id);
      continue;
    }
    const std::int64_t arrival = detail::now_ns();
    camera::CapturedFrame f;
    f.buffer_id = id;
    f.exposure_ns = static_cast<std::int64_t>(config.exposure_us * 1000.0);
    f.complete_ns = arrival;
    camera::MappedFrame m;
    if (has_image_leader(b)) {
      gint x = 0, y = 0, w = 0, h = 0;
      arv_buffer_get_image_region(b, &x, &y, &w, &h);
      // A leader without a region (seen on frames the simulator cut short): the applied window.
      f.window = w > 0 && h > 0 ? SensorWindow{x - origin_x, y - origin_y, w, h}
                                : detail::unpack(window_applied.load(std::memory_order_acquire));
      const auto camera_ns = static_cast<std::int64_t>(static_cast<double>(arv_buffer_get_timestamp(b)) * ns_per_tick);
      m = config.clock == CameraClock::host_realtime
              ? mapper.map_synchronised(camera_ns, detail::monotonic_minus_realtime_ns(), arrival)
              : mapper.map(camera_ns, arrival, arv_buffer_get_frame_id(b));
    } else {
      f.window = detail::unpack(window_applied.load(std::memory_order_acquire));
      // A frame closed by frame-retention still has its leader's timestamp: with a synchronised
      // clock that places it exactly; otherwise its arrival does (less surely).
      m = config.clock == CameraClock::host_realtime && has_leader(b)
              ? mapper.map_synchronised(static_cast<std::int64_t>(static_cast<double>(arv_buffer_get_timestamp(b)) * ns_per_tick),
                                        detail::monotonic_minus_realtime_ns(), arrival)
              : mapper.map_by_arrival(arrival);
    }
    f.trigger_sequence = m.trigger_sequence;
    f.trigger_ns = m.trigger_ns;
    f.exposure_start_ns = m.exposure_start_ns;
    const std::size_t bytes = static_cast<std::size_t>(std::max(f.window.width, 0)) * static_cast<std::size_t>(std::max(f.window.height, 0));
    f.bytes = static_cast<std::uint32_t>(std::min(bytes, slot.capacity));
    f.status = status == ARV_BUFFER_STATUS_SUCCESS && bytes <= slot.capacity && m.certain
                   ? camera::FrameStatus::complete
                   : camera::FrameStatus::incomplete;
    if (!m.certain) {
      frames_unplaced.fetch_add(1, std::memory_order_relaxed);
    } else if (status == ARV_BUFFER_STATUS_MISSING_PACKETS) {
      status_missing_packets.fetch_add(1, std::memory_order_relaxed);
    } else if (status == ARV_BUFFER_STATUS_TIMEOUT) {
      status_timeout.fetch_add(1, std::memory_order_relaxed);
    } else if (f.status == camera::FrameStatus::incomplete) {
      status_other.fetch_add(1, std::memory_order_relaxed);
    }

    // Triggers between the last frame and this one: lost for want of a buffer when Aravis met
    // packets with no buffer to put them in meanwhile (its underrun statistic counts packets,
    // not frames), otherwise lost by the camera (or on the wire, whole).
    guint64 completed = 0, failures = 0, under = 0;
    arv_stream_get_statistics(stream, &completed, &failures, &under);
    underrun_packets.store(underruns_base.load(std::memory_order_relaxed) + under, std::memory_order_relaxed);
    if (is_gv) {  // GigE Vision streams count packets
      guint64 resent = 0, missing = 0;
      arv_gv_stream_get_statistics(ARV_GV_STREAM(stream), &resent, &missing);
      missing_packets.store(missing_packets_base.load(std::memory_order_relaxed) + missing, std::memory_order_relaxed);
      resent_packets.store(resent_base.load(std::memory_order_relaxed) + resent, std::memory_order_relaxed);
    }
    if (last_sequence >= 0 && f.trigger_sequence > last_sequence + 1) {
      const auto gap = static_cast<std::uint64_t>(f.trigger_sequence - last_sequence - 1);
      (under > underruns_at_last_frame ? underruns : sensor_drops).fetch_add(gap, std::memory_order_relaxed);
    }
    underruns_at_last_frame = under;
    last_sequence = std::max(last_sequence, f.trigger_sequence);
    clock_offset.store(mapper.offset_ns(), std::memory_order_relaxed);
    timestamps_locked.store(mapper.locked(), std::memory_order_relaxed);

    frames.fetch_add(1, std::memory_order_relaxed);
    if (f.status == camera::FrameStatus::incomplete) incomplete.fetch_add(1, std::memory_order_relaxed);
    slot.where.store(detail::kDelivered, std::memory_order_release);
    last_done.store(std::max(last_done.load(std::memory_order_relaxed), f.trigger_sequence), std::memory_order_release);
    if (handler != nullptr) {
      handler->on_frame(f);
    } else {
      delivered.push(f);  // room for every buffer id: cannot be full
      delivery_word.fetch_add(1, std::memory_order_release);
      detail::futex_wake(delivery_word);
    }
  }
}

}  // namespace dartcatch::aravis
