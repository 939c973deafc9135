// Capture. Each camera delivers a filled pool slot (the camera wrote the pixels straight into
// shared memory) to CaptureHandler on its own delivery thread, which stamps the slot's header
// (trigger, times, window, status) and publishes it to the detector workers there and then: no
// thread has to wake up between "frame complete" and "a worker is rung". The capture thread,
// one per camera, only keeps its camera supplied with empty slots.
#include <ctime>
#include <string>

#include "dartcatch/rt/pipeline/own_frame_clock.hpp"
#include "dartcatch/shm/camera_stream_counters.hpp"
#include "pipeline/pipeline_state.hpp"

namespace dartcatch::rt {

void CaptureHandler::on_frame(const camera::CapturedFrame& frame) noexcept { state_.publish_frame(camera_, frame); }

void LivePipeline::State::publish_frame(int camera_index, const camera::CapturedFrame& frame) noexcept {
  const hot_path::HotScope hot;  // this is the camera's thread, but our code
  shm::Publisher& publisher = publishers[static_cast<std::size_t>(camera_index)];
  auto loan = publisher.reattach(frame.buffer_id);
  if (!loan) {
    // Not a slot this camera was given: nothing to publish, but the frame is not lost silently.
    counters.frames_lost_in_transport.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  shm::FrameHeader& h = loan->header();
  h.trigger_sequence = static_cast<std::uint64_t>(frame.trigger_sequence);
  h.trigger_ns = static_cast<std::uint64_t>(frame.trigger_ns);
  h.exposure_start_ns = static_cast<std::uint64_t>(frame.exposure_start_ns);
  h.exposure_us = static_cast<std::uint32_t>(frame.exposure_ns / 1000);
  h.payload_bytes = frame.bytes;
  h.width = static_cast<std::uint16_t>(frame.window.width);
  h.height = static_cast<std::uint16_t>(frame.window.height);
  h.roi = shm::Roi{static_cast<std::uint16_t>(frame.window.x), static_cast<std::uint16_t>(frame.window.y),
                   static_cast<std::uint16_t>(frame.window.width), static_cast<std::uint16_t>(frame.window.height)};
  h.camera = static_cast<std::uint8_t>(camera_index);
  h.status = frame.status == camera::FrameStatus::complete ? shm::FrameStatus::ok : shm::FrameStatus::incomplete;
  for (auto& t : h.stage_ns) t = 0;
  h.stage_ns[static_cast<int>(shm::Stage::trigger)] = static_cast<std::uint64_t>(frame.trigger_ns);
  h.stage_ns[static_cast<int>(shm::Stage::exposure)] = static_cast<std::uint64_t>(frame.exposure_start_ns);
  h.stage_ns[static_cast<int>(shm::Stage::frame_complete)] = static_cast<std::uint64_t>(frame.complete_ns);

  counters.frames_captured.fetch_add(1, std::memory_order_relaxed);
  if (frame.status != camera::FrameStatus::complete) counters.frames_incomplete.fetch_add(1, std::memory_order_relaxed);
  publisher.publish(std::move(*loan));
  // Only the frame's worker is woken; the others release it when they next look (their own
  // next frame or their wait slice), which needs no hurry: the pool has many frames' slots.
  worker_bells[static_cast<std::size_t>(
                   worker_of_frame(frame.trigger_sequence, camera_index, camera_count, worker_count))]
      ->ring();
}

namespace {

std::uint64_t to_ns(const timespec& t) {
  return static_cast<std::uint64_t>(t.tv_sec) * 1'000'000'000u + static_cast<std::uint64_t>(t.tv_nsec);
}

}  // namespace

void LivePipeline::State::capture_loop(int camera_index) {
  ThreadPlacement placement = config.capture;
  placement.name += std::to_string(camera_index);
  note_warnings(place_this_thread(placement));
  camera::Camera& camera = *cameras[static_cast<std::size_t>(camera_index)];
  shm::Publisher& publisher = publishers[static_cast<std::size_t>(camera_index)];
  threads_ready.fetch_add(1);
  hot_path::mark_this_thread_hot();

  timespec next{};
  clock_gettime(CLOCK_MONOTONIC, &next);
  while (running.load(std::memory_order_relaxed)) {
    // Every free slot goes to the camera; a camera without a queued buffer loses the frame.
    for (;;) {
      auto loan = publisher.loan();
      if (!loan) break;
      const std::uint32_t slot = loan->slot();
      const auto payload = loan->payload();
      const camera::FrameBuffer buffer{reinterpret_cast<std::uint8_t*>(payload.data()), payload.size(), slot};
      std::move(*loan).detach();  // before the camera can deliver it
      if (!camera.queue_buffer(buffer)) {
        (void)publisher.reattach(slot);  // the camera is full: the slot returns to the pool
        break;
      }
    }
    shm::store_stream_counters(camera.counters(), to_ns(next), publisher.camera_counters());
    // Absolute times: the refills keep their rate however long one took.
    next.tv_nsec += kRefillPeriodNs;
    if (next.tv_nsec >= 1'000'000'000) {
      next.tv_nsec -= 1'000'000'000;
      ++next.tv_sec;
    }
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
  }
  clock_gettime(CLOCK_MONOTONIC, &next);
  shm::store_stream_counters(camera.counters(), to_ns(next), publisher.camera_counters());
}

}  // namespace dartcatch::rt
