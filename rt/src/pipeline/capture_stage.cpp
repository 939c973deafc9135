// The capture threads: one per camera. Each keeps its camera supplied with empty pool slots
// (the camera writes the pixels straight into shared memory) and publishes every filled slot to
// the detector workers with its header: trigger, times, window, status.
#include <string>

#include "pipeline/pipeline_state.hpp"

namespace dartcatch::rt {

void LivePipeline::State::capture_loop(int camera_index) {
  ThreadPlacement placement = config.capture;
  placement.name += std::to_string(camera_index);
  note_warnings(place_this_thread(placement));
  camera::Camera& camera = *cameras[static_cast<std::size_t>(camera_index)];
  shm::Publisher& publisher = publishers[static_cast<std::size_t>(camera_index)];
  std::vector<std::optional<shm::Loan>>& held = loans[static_cast<std::size_t>(camera_index)];
  threads_ready.fetch_add(1);
  hot_path::mark_this_thread_hot();

  while (running.load(std::memory_order_relaxed)) {
    // Every free slot goes to the camera; a camera without a queued buffer loses the frame.
    for (;;) {
      auto loan = publisher.loan();
      if (!loan) break;
      const std::uint32_t slot = loan->slot();
      const auto payload = loan->payload();
      const camera::FrameBuffer buffer{reinterpret_cast<std::uint8_t*>(payload.data()), payload.size(), slot};
      if (!camera.queue_buffer(buffer)) break;  // the loan returns to the pool
      held[slot].emplace(std::move(*loan));
    }
    const auto frame = camera.wait_frame(kWaitSliceNs);
    if (!frame || frame->buffer_id >= held.size() || !held[frame->buffer_id]) continue;
    shm::Loan loan = std::move(*held[frame->buffer_id]);
    held[frame->buffer_id].reset();

    shm::FrameHeader& h = loan.header();
    h.trigger_sequence = static_cast<std::uint64_t>(frame->trigger_sequence);
    h.trigger_ns = static_cast<std::uint64_t>(frame->trigger_ns);
    h.exposure_start_ns = static_cast<std::uint64_t>(frame->exposure_start_ns);
    h.exposure_us = static_cast<std::uint32_t>(frame->exposure_ns / 1000);
    h.payload_bytes = frame->bytes;
    h.width = static_cast<std::uint16_t>(frame->window.width);
    h.height = static_cast<std::uint16_t>(frame->window.height);
    h.roi = shm::Roi{static_cast<std::uint16_t>(frame->window.x), static_cast<std::uint16_t>(frame->window.y),
                     static_cast<std::uint16_t>(frame->window.width), static_cast<std::uint16_t>(frame->window.height)};
    h.camera = static_cast<std::uint8_t>(camera_index);
    h.status = frame->status == camera::FrameStatus::complete ? shm::FrameStatus::ok : shm::FrameStatus::incomplete;
    for (auto& t : h.stage_ns) t = 0;
    h.stage_ns[static_cast<int>(shm::Stage::trigger)] = static_cast<std::uint64_t>(frame->trigger_ns);
    h.stage_ns[static_cast<int>(shm::Stage::exposure)] = static_cast<std::uint64_t>(frame->exposure_start_ns);
    h.stage_ns[static_cast<int>(shm::Stage::frame_complete)] = static_cast<std::uint64_t>(frame->complete_ns);

    counters.frames_captured.fetch_add(1, std::memory_order_relaxed);
    if (frame->status != camera::FrameStatus::complete) counters.frames_incomplete.fetch_add(1, std::memory_order_relaxed);
    publisher.publish(std::move(loan));
    for (auto& bell : worker_bells) bell->ring();
  }
}

}  // namespace dartcatch::rt
