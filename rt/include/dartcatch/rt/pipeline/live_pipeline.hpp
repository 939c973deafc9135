#pragma once
// The live pipeline (docs/pipeline.md): per camera a capture thread that keeps the camera
// supplied with shm pool slots and publishes each filled slot (zero copy); detector workers
// that share the frames by trigger sequence; one tracker thread that pairs the frames of each
// trigger with a bounded wait, runs the stereo tracker, hands hit predictions to the setpoint
// sink, publishes the latest state and per-frame stage times into shm, and sends each camera
// the window to read next. Everything is allocated by create()/start(); the threads' loops do
// not allocate, lock or throw.
#include <atomic>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "dartcatch/drivers/camera/camera.hpp"
#include "dartcatch/drivers/camera_model.hpp"
#include "dartcatch/drivers/error.hpp"
#include "dartcatch/drivers/setpoint/setpoint_sink.hpp"
#include "dartcatch/rt/pipeline/frame_log.hpp"
#include "dartcatch/rt/pipeline/latency_histogram.hpp"
#include "dartcatch/rt/pipeline/live_config.hpp"
#include "dartcatch/rt/pipeline/stereo_pairing.hpp"
#include "dartcatch/rt/runtime/realtime.hpp"

namespace dartcatch::rt {

// Monotonic counts, readable from any thread while running.
struct PipelineCounters {
  std::uint64_t frames_captured = 0;    // filled slots published by the capture threads
  std::uint64_t frames_incomplete = 0;  // of those, reported incomplete by the camera
  std::uint64_t frames_detected = 0;    // run through a detector
  std::uint64_t frames_lost_in_transport = 0;  // shm ring full or worker->tracker queue full
  std::uint64_t triggers_processed = 0;
  std::uint64_t triggers_partial = 0;   // processed without every camera's frame
  std::uint64_t frames_paired = 0;      // frames that went into processed triggers
  std::uint64_t frames_late = 0;        // arrived after their trigger was processed: dropped
  // Dropped with their trigger, unprocessed, when more triggers were pending than the pairing
  // holds (StereoPairing::kPending: the tracker stalled that many trigger periods).
  std::uint64_t frames_pairing_overflow = 0;
  std::uint64_t setpoints = 0;
  std::uint64_t windowed_frames = 0;    // frames that were ROI windows
  std::uint64_t full_frames = 0;
  std::uint64_t windowed_pixels = 0;    // pixels processed in windowed frames
  std::uint64_t full_pixels = 0;
  std::uint64_t tracks_started = 0;
  // ROI engagement: frames from the most recent track start (a trajectory's second
  // measurement, when it can first predict) while searching full frames, to the first trigger
  // whose frames were all windows.
  std::uint64_t roi_engagements = 0;
  std::uint64_t roi_engage_frames_max = 0;
  // Against the trigger source's events (LivePipelineConfig::trigger_log; 0 without one).
  std::uint64_t trigger_events_matched = 0;
  std::uint64_t trigger_events_matched_late = 0;    // of those: logged after their frames were processed
  std::uint64_t triggers_without_event = 0;         // frames whose trigger the source never reported
  std::uint64_t trigger_events_without_frames = 0;  // pulses no camera delivered a frame for
  std::uint64_t trigger_time_mismatches = 0;        // frames' trigger time and the event's disagree
};

// Latency per stage (µs), from the frames' timestamps, measured on the tracker thread.
struct StageLatencies {
  LatencyHistogram complete_to_detection;   // frame complete -> detector done (per frame)
  LatencyHistogram complete_to_worker;      // frame complete -> a worker has it (the hand-offs)
  LatencyHistogram detection_to_track;      // last detector done -> tracker done (per trigger)
  LatencyHistogram track_to_setpoint;       // tracker done -> setpoint handed to the sink
  LatencyHistogram complete_to_setpoint;    // last frame complete -> setpoint (per setpoint)
  LatencyHistogram complete_to_setpoint_windowed;  // the same, triggers read as ROI windows
  LatencyHistogram trigger_to_setpoint;     // hardware trigger -> setpoint
};

struct PipelineStartReport {
  std::vector<std::string> warnings;  // real-time set-up steps that were not permitted
};

class LivePipeline {
 public:
  // `cameras` (not started), `models` (their calibrations, same order) and `sink` must outlive
  // the pipeline. Creates the shm segments (<prefix>-cam<N>) and every buffer.
  static Result<std::unique_ptr<LivePipeline>> create(const LivePipelineConfig& config,
                                                      std::vector<camera::Camera*> cameras,
                                                      std::vector<CameraModel> models,
                                                      setpoint::SetpointSink& sink);
  ~LivePipeline();

  // Starts the threads, then the cameras. Real-time set-up that is not permitted degrades with
  // warnings (in the report), never fails; a camera that cannot start does.
  Result<PipelineStartReport> start();
  // Stops the cameras, then the threads (joins); idempotent.
  void stop();

  PipelineCounters counters() const;
  // Camera `index`'s stream statistics as its shm segment shows them to other processes (the
  // capture thread copies them in every 1 ms, and once more when it stops).
  camera::CameraCounters camera_stream_counters(std::size_t index) const;
  // Valid after stop() (the tracker thread owns them while running).
  const StageLatencies& latencies() const;
  // What the tracker saw of each frame (LivePipelineConfig::frame_log_capacity entries at
  // most; the rest counted in overflowed()). Valid after stop(), like latencies().
  const FrameLog& frame_log() const;
  // Live view for a status line: median and p99 of frame complete -> setpoint so far (µs).
  double live_complete_to_setpoint_p50_us() const;
  double live_complete_to_setpoint_p99_us() const;

  struct State;  // threads, queues, shm endpoints (live_pipeline.cpp)

 private:
  explicit LivePipeline(std::unique_ptr<State> state);
  std::unique_ptr<State> state_;
};

}  // namespace dartcatch::rt
