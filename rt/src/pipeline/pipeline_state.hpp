#pragma once
// The live pipeline's shared state: what create() builds and the stage threads use. Each member
// is written by one thread only (named in its comment) or is atomic.
#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include "dartcatch/rt/detector/detector.hpp"
#include "dartcatch/rt/pipeline/detection_message.hpp"
#include "dartcatch/rt/pipeline/doorbell.hpp"
#include "dartcatch/rt/pipeline/frame_log.hpp"
#include "dartcatch/rt/pipeline/setpoint_formation.hpp"
#include "dartcatch/rt/pipeline/live_pipeline.hpp"
#include "dartcatch/rt/pipeline/trigger_accounting.hpp"
#include "dartcatch/rt/pipeline/roi_predictor.hpp"
#include "dartcatch/rt/pipeline/transmit_telemetry.hpp"
#include "dartcatch/rt/runtime/clock.hpp"
#include "dartcatch/rt/runtime/hot_path.hpp"
#include "dartcatch/rt/stereo_tracker.hpp"
#include "dartcatch/shm/publisher.hpp"
#include "dartcatch/shm/spsc_ring.hpp"
#include "dartcatch/shm/subscriber.hpp"

namespace dartcatch::rt {

// How long a stage thread sleeps in its wait for work before it re-checks for shutdown.
inline constexpr std::int64_t kWaitSliceNs = 5'000'000;
// How often a capture thread tops up its camera's buffers. Not on any frame's path: a camera
// holds up to the pool's slots, many frame periods' worth.
inline constexpr std::int64_t kRefillPeriodNs = 1'000'000;

// An in-process single-producer single-consumer queue of detection messages (worker -> tracker).
class MessageQueue {
 public:
  explicit MessageQueue(std::uint32_t capacity);
  bool push(const DetectionMessage& m) noexcept { return ring_->try_push(m); }
  bool pop(DetectionMessage& m) noexcept { return ring_->try_pop(m); }

 private:
  using Ring = shm::SpscRing<DetectionMessage>;
  std::unique_ptr<std::byte[]> storage_;
  Ring* ring_;
};

struct AtomicCounters {
  std::atomic<std::uint64_t> frames_captured{0}, frames_incomplete{0}, frames_detected{0},
      frames_lost_in_transport{0}, triggers_processed{0}, triggers_partial{0}, frames_late{0}, frames_pairing_overflow{0}, setpoints{0},
      windowed_frames{0}, full_frames{0}, windowed_pixels{0}, full_pixels{0}, tracks_started{0},
      roi_engagements{0}, roi_engage_frames_max{0}, frames_paired{0}, trigger_events_matched{0}, trigger_events_matched_late{0},
      triggers_without_event{0}, trigger_events_without_frames{0}, trigger_time_mismatches{0};
};

// Publishes a camera's filled slots from the camera's own delivery thread (capture_stage.cpp).
class CaptureHandler final : public camera::FrameHandler {
 public:
  CaptureHandler(LivePipeline::State& state, int camera) : state_(state), camera_(camera) {}
  void on_frame(const camera::CapturedFrame& frame) noexcept override;

 private:
  LivePipeline::State& state_;
  int camera_;
};

struct LivePipeline::State {
  LivePipelineConfig config;
  std::vector<camera::Camera*> cameras;
  std::vector<CameraModel> models;
  setpoint::SetpointSink* sink = nullptr;
  // The sink's transmit stamps into camera 0's segment (its service thread writes; none of ours).
  std::unique_ptr<TransmitTelemetry> transmit_telemetry;
  int camera_count = 0;
  int worker_count = 0;

  // Per camera. The capture thread loans slots and hands them to the camera, detached (by slot
  // index only); the camera's delivery thread (CaptureHandler) reattaches and publishes them.
  // Loaning (the pool's free list) and publishing (the readers' rings) touch different parts
  // of the channel, so one thread each is safe, and no Loan object is shared between them.
  std::vector<shm::Publisher> publishers;
  std::vector<std::unique_ptr<CaptureHandler>> capture_handlers;
  std::vector<std::vector<shm::Subscriber>> subscribers;  // [worker][camera]; that worker
  std::vector<Detector> detectors;                        // per worker; that worker
  std::vector<std::unique_ptr<Doorbell>> worker_bells;    // rung by capture, waited by the worker
  std::vector<std::unique_ptr<MessageQueue>> to_tracker;  // per worker
  Doorbell tracker_bell;

  std::unique_ptr<StereoTracker> tracker;  // tracker thread
  std::unique_ptr<RoiPredictor> roi;       // tracker thread
  std::unique_ptr<StereoPairing> pairing;  // tracker thread
  TriggerAccounting trigger_accounting{nullptr};  // tracker thread
  StageLatencies latencies;                // tracker thread (read after stop)
  std::unique_ptr<FrameLog> frame_log;     // tracker thread (read after stop)
  std::atomic<std::uint64_t> live_p50_ns{0}, live_p99_ns{0};

  AtomicCounters counters;
  std::atomic<bool> running{false};
  bool started = false;
  std::vector<std::thread> threads;
  std::mutex warnings_mutex;          // start-up only: the threads report their set-up
  std::vector<std::string> warnings;  // from the threads' real-time set-up (before they run)
  std::atomic<int> threads_ready{0};

  void capture_loop(int camera);
  void publish_frame(int camera, const camera::CapturedFrame& frame) noexcept;
  void detector_loop(int worker);
  void tracker_loop();
  void note_warnings(const SetupOutcome& outcome);
};


}  // namespace dartcatch::rt
