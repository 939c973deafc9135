// The detector workers. Every worker sees every frame (shm fan-out) and runs the detector on
// its share — frame f = sequence * cameras + camera goes to worker f mod workers — so the work
// is split without a shared queue; the other frames it releases at once. Results go to the
// tracker by value, and the slot is released as soon as the detector is done.
#include <algorithm>
#include <string>

#include "dartcatch/rt/pipeline/own_frame_clock.hpp"
#include "pipeline/pipeline_state.hpp"

namespace dartcatch::rt {

void LivePipeline::State::detector_loop(int worker) {
  ThreadPlacement placement = config.detector_thread;
  placement.name += std::to_string(worker);
  if (static_cast<std::size_t>(worker) < config.worker_cpus.size() && !config.worker_cpus[static_cast<std::size_t>(worker)].empty()) {
    placement.cpus = config.worker_cpus[static_cast<std::size_t>(worker)];
  }
  note_warnings(place_this_thread(placement));
  auto& mine = subscribers[static_cast<std::size_t>(worker)];
  Detector& detector = detectors[static_cast<std::size_t>(worker)];
  Doorbell& bell = *worker_bells[static_cast<std::size_t>(worker)];
  MessageQueue& out = *to_tracker[static_cast<std::size_t>(worker)];
  DetectionMessage message;
  OwnFrameClock due(worker, camera_count, worker_count);
  threads_ready.fetch_add(1);
  hot_path::mark_this_thread_hot();

  while (running.load(std::memory_order_relaxed)) {
    if (config.wake_ahead_ns > 0 && due.known()) {
      bell.wait_expecting(due.next_ns(), config.wake_ahead_ns, kWaitSliceNs);
    } else {
      bell.wait(kWaitSliceNs);
    }
    bool any = true;
    while (any) {
      any = false;
      for (int c = 0; c < camera_count; ++c) {
        auto sample = mine[static_cast<std::size_t>(c)].take();
        if (!sample) continue;
        any = true;
        const shm::FrameHeader& h = sample->header();
        if (worker_of_frame(static_cast<std::int64_t>(h.trigger_sequence), c, camera_count, worker_count) != worker) {
          continue;  // another worker's frame; the sample is released here
        }
        message.trigger_sequence = static_cast<std::int64_t>(h.trigger_sequence);
        message.camera = c;
        message.incomplete = h.status != shm::FrameStatus::ok;
        message.exposure_ns = static_cast<std::int64_t>(h.exposure_us) * 1000;
        message.window = SensorWindow{h.roi.x, h.roi.y, h.roi.width, h.roi.height};
        message.times.trigger_ns = static_cast<std::int64_t>(h.stage_ns[static_cast<int>(shm::Stage::trigger)]);
        message.times.exposure_start_ns = static_cast<std::int64_t>(h.stage_ns[static_cast<int>(shm::Stage::exposure)]);
        message.times.frame_complete_ns = static_cast<std::int64_t>(h.stage_ns[static_cast<int>(shm::Stage::frame_complete)]);
        message.times.captured_ns = monotonic_ns();
        due.saw(static_cast<std::int64_t>(h.trigger_sequence), static_cast<std::int64_t>(h.trigger_ns),
                message.times.captured_ns);
        message.candidate_count = 0;
        message.pixels = 0;
        message.usable = false;
        if (!message.incomplete && h.payload_bytes >= static_cast<std::uint32_t>(h.roi.width) * h.roi.height) {
          const BayerView view{reinterpret_cast<const std::uint8_t*>(sample->payload().data()), h.roi.width,
                               h.roi.height, h.roi.width, h.roi.x, h.roi.y};
          const auto found = detector.detect(view);
          const std::size_t n = std::min<std::size_t>(found.size(), kMaxCandidatesPerFrame);
          std::copy_n(found.begin(), n, message.candidates.begin());
          message.candidate_count = static_cast<int>(n);
          message.pixels = static_cast<std::uint32_t>(h.roi.width) * h.roi.height;
          message.usable = true;
          counters.frames_detected.fetch_add(1, std::memory_order_relaxed);
        }
        (void)sample->release();
        message.times.detection_done_ns = monotonic_ns();
        if (out.push(message)) {
          tracker_bell.ring();
        } else {
          counters.frames_lost_in_transport.fetch_add(1, std::memory_order_relaxed);
        }
      }
    }
  }
}

}  // namespace dartcatch::rt
