// Building, starting and stopping the live pipeline; the stage loops are in capture_stage.cpp,
// detector_stage.cpp and tracker_stage.cpp.
#include "dartcatch/rt/pipeline/live_pipeline.hpp"

#include <algorithm>
#include <chrono>
#include <string>

#include "dartcatch/shm/camera_stream_counters.hpp"
#include "pipeline/pipeline_state.hpp"

namespace dartcatch::rt {

MessageQueue::MessageQueue(std::uint32_t capacity)
    : storage_(new std::byte[Ring::bytes_for(capacity) + 64]), ring_(nullptr) {
  // The ring's indices sit on their own cache lines: start it on a line boundary.
  const auto address = reinterpret_cast<std::uintptr_t>(storage_.get());
  ring_ = Ring::construct_at(storage_.get() + ((64 - address % 64) % 64), capacity);
}

namespace {

std::uint32_t next_power_of_two(std::uint32_t n) {
  std::uint32_t p = 1;
  while (p < n) p <<= 1;
  return p;
}

std::string segment_name(const LivePipelineConfig& config, int camera) {
  return config.shm_prefix + "-cam" + std::to_string(camera);
}

}  // namespace

void LivePipeline::State::note_warnings(const SetupOutcome& outcome) {
  if (outcome.warnings.empty()) return;
  const std::lock_guard lock(warnings_mutex);
  warnings.insert(warnings.end(), outcome.warnings.begin(), outcome.warnings.end());
}

Result<std::unique_ptr<LivePipeline>> LivePipeline::create(const LivePipelineConfig& config,
                                                           std::vector<camera::Camera*> cameras,
                                                           std::vector<CameraModel> models,
                                                           setpoint::SetpointSink& sink) {
  if (cameras.size() < 2 || cameras.size() > static_cast<std::size_t>(kMaxCameras)) {
    return fail("live pipeline: needs 2.." + std::to_string(kMaxCameras) + " cameras, got " +
                std::to_string(cameras.size()));
  }
  if (models.size() != cameras.size()) return fail("live pipeline: one camera model per camera is needed");
  if (config.detector_workers < 1 || config.detector_workers > 16) {
    return fail("live pipeline: detector.workers must be 1..16, got " + std::to_string(config.detector_workers));
  }
  auto state = std::make_unique<State>();
  State& s = *state;
  s.config = config;
  s.cameras = std::move(cameras);
  s.models = std::move(models);
  s.sink = &sink;
  s.camera_count = static_cast<int>(s.cameras.size());
  s.worker_count = config.detector_workers;
  s.trigger_accounting = TriggerAccounting(config.trigger_log, config.trigger_match_tolerance_ns);

  int max_w = 0, max_h = 0;
  for (const CameraModel& m : s.models) {
    max_w = std::max(max_w, m.calibration().image_width);
    max_h = std::max(max_h, m.calibration().image_height);
  }
  shm::SegmentConfig segment;
  segment.slot_count = std::max<std::uint32_t>(config.pool_slots, 4);
  segment.max_frame_bytes = static_cast<std::uint32_t>(max_w * max_h);
  segment.max_readers = static_cast<std::uint32_t>(s.worker_count);
  segment.reader_ring_capacity = next_power_of_two(segment.slot_count);
  segment.telemetry_capacity = 4096;
  for (int c = 0; c < s.camera_count; ++c) {
    auto publisher = shm::Publisher::create(segment_name(config, c), segment);
    if (!publisher) return fail("live pipeline: camera " + std::to_string(c) + ": " + publisher.error().message);
    s.publishers.push_back(std::move(*publisher));
    s.capture_handlers.push_back(std::make_unique<CaptureHandler>(s, c));
    s.cameras[static_cast<std::size_t>(c)]->set_frame_handler(s.capture_handlers.back().get());
  }
  s.subscribers.resize(static_cast<std::size_t>(s.worker_count));
  for (int w = 0; w < s.worker_count; ++w) {
    for (int c = 0; c < s.camera_count; ++c) {
      auto subscriber = shm::Subscriber::attach(segment_name(config, c), &segment);
      if (!subscriber) return fail("live pipeline: worker " + std::to_string(w) + ": " + subscriber.error().message);
      s.subscribers[static_cast<std::size_t>(w)].push_back(std::move(*subscriber));
    }
    s.detectors.emplace_back(config.detector, max_w, max_h, config.detector_implementation);
    s.worker_bells.push_back(std::make_unique<Doorbell>());
    // Room for every slot of every camera: a worker can never hold more messages than that.
    s.to_tracker.push_back(std::make_unique<MessageQueue>(next_power_of_two(segment.slot_count * 2 * 4)));
  }
  s.tracker = std::make_unique<StereoTracker>(s.models, config.stereo);
  s.roi = std::make_unique<RoiPredictor>(config.roi, s.models);
  s.pairing = std::make_unique<StereoPairing>(s.camera_count, config.pairing.max_wait_ns);
  s.frame_log = std::make_unique<FrameLog>(config.frame_log_capacity);
  // Last, so no failure above leaves the sink calling into a pipeline that was never made.
  s.transmit_telemetry = std::make_unique<TransmitTelemetry>(s.publishers[0].can_tx(), s.publishers[0].can_tx_counters());
  if (sink.set_transmit_listener(s.transmit_telemetry.get())) {
    s.publishers[0].can_tx_counters().active.store(1, std::memory_order_release);
  }
  return std::unique_ptr<LivePipeline>(new LivePipeline(std::move(state)));
}

LivePipeline::LivePipeline(std::unique_ptr<State> state) : state_(std::move(state)) {}

// The sink outlives the pipeline and may still be sending: it lets go of the segment first.
LivePipeline::~LivePipeline() {
  stop();
  state_->sink->set_transmit_listener(nullptr);
}

Result<PipelineStartReport> LivePipeline::start() {
  State& s = *state_;
  if (s.started) return fail("live pipeline: already started");
  s.started = true;
  s.running.store(true);
  const int total = s.camera_count + s.worker_count + 1;
  s.threads.emplace_back([&s] { s.tracker_loop(); });
  for (int w = 0; w < s.worker_count; ++w) s.threads.emplace_back([&s, w] { s.detector_loop(w); });
  for (int c = 0; c < s.camera_count; ++c) s.threads.emplace_back([&s, c] { s.capture_loop(c); });
  // The threads place themselves (priority, CPUs) and report before the cameras expose.
  while (s.threads_ready.load() < total) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  for (int c = 0; c < s.camera_count; ++c) {
    if (auto started = s.cameras[static_cast<std::size_t>(c)]->start(); !started) {
      stop();
      return fail("live pipeline: camera " + std::to_string(c) + ": " + started.error().message);
    }
  }
  PipelineStartReport report;
  const std::lock_guard lock(s.warnings_mutex);
  report.warnings = s.warnings;
  return report;
}

void LivePipeline::stop() {
  State& s = *state_;
  if (!s.started) return;
  for (camera::Camera* camera : s.cameras) camera->stop();
  s.running.store(false);
  for (auto& bell : s.worker_bells) bell->ring();
  s.tracker_bell.ring();
  for (std::thread& t : s.threads) {
    if (t.joinable()) t.join();
  }
  s.threads.clear();
  // Buffers the cameras still held go back to the pool.
  for (int c = 0; c < s.camera_count; ++c) {
    while (const auto buffer = s.cameras[static_cast<std::size_t>(c)]->take_back_buffer()) {
      (void)s.publishers[static_cast<std::size_t>(c)].reattach(buffer->id);  // dropped: back to the pool
    }
  }
  s.started = false;
}

camera::CameraCounters LivePipeline::camera_stream_counters(std::size_t index) const {
  if (index >= state_->publishers.size()) return {};
  return shm::load_stream_counters(state_->publishers[index].camera_counters());
}

PipelineCounters LivePipeline::counters() const {
  const AtomicCounters& a = state_->counters;
  PipelineCounters c;
  c.frames_captured = a.frames_captured.load();
  c.frames_incomplete = a.frames_incomplete.load();
  c.frames_detected = a.frames_detected.load();
  c.frames_lost_in_transport = a.frames_lost_in_transport.load();
  for (const shm::Publisher& p : state_->publishers) c.frames_lost_in_transport += p.counters().ring_full_drops.load();
  c.triggers_processed = a.triggers_processed.load();
  c.triggers_partial = a.triggers_partial.load();
  c.frames_paired = a.frames_paired.load();
  c.frames_late = a.frames_late.load();
  c.frames_pairing_overflow = a.frames_pairing_overflow.load();
  c.trigger_events_matched = a.trigger_events_matched.load();
  c.trigger_events_matched_late = a.trigger_events_matched_late.load();
  c.triggers_without_event = a.triggers_without_event.load();
  c.trigger_events_without_frames = a.trigger_events_without_frames.load();
  c.trigger_time_mismatches = a.trigger_time_mismatches.load();
  c.setpoints = a.setpoints.load();
  c.windowed_frames = a.windowed_frames.load();
  c.full_frames = a.full_frames.load();
  c.windowed_pixels = a.windowed_pixels.load();
  c.full_pixels = a.full_pixels.load();
  c.tracks_started = a.tracks_started.load();
  c.roi_engagements = a.roi_engagements.load();
  c.roi_engage_frames_max = a.roi_engage_frames_max.load();
  return c;
}

const StageLatencies& LivePipeline::latencies() const { return state_->latencies; }

const FrameLog& LivePipeline::frame_log() const { return *state_->frame_log; }

double LivePipeline::live_complete_to_setpoint_p50_us() const { return 1e-3 * static_cast<double>(state_->live_p50_ns.load()); }
double LivePipeline::live_complete_to_setpoint_p99_us() const { return 1e-3 * static_cast<double>(state_->live_p99_ns.load()); }

}  // namespace dartcatch::rt
