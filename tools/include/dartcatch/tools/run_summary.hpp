#pragma once
// What `dartcatch run` reports: the live status line and, at exit, the summary (text and
// --summary-json).
#include <cstdint>
#include <filesystem>
#include <string>

#include "dartcatch/drivers/camera/camera.hpp"
#include "dartcatch/drivers/error.hpp"
#include "dartcatch/rt/pipeline/live_pipeline.hpp"

namespace dartcatch::tools {

struct StageSummary {
  double median_us = 0, p99_us = 0, max_us = 0;
  std::uint64_t count = 0;
};

struct RunSummary {
  double seconds = 0;
  std::uint64_t triggers = 0;           // triggers the cameras exposed on (per camera)
  std::uint64_t camera_frames = 0;      // triggers x cameras the sensors finished with
  std::uint64_t frames = 0;             // frames delivered by the cameras
  std::uint64_t frames_dropped = 0;     // lost anywhere: camera, no buffer, transport, late
  std::uint64_t frames_incomplete = 0;
  int throws = 0;                       // landed during the run
  int throws_tracked = 0;               // with a setpoint before their impact
  int catches = 0;
  std::uint64_t setpoints = 0;
  bool allocations_counted = false;
  std::uint64_t allocations_after_warmup = 0;
  double pixels_per_frame_roi = 0;      // mean pixels processed per windowed frame
  double pixels_per_frame_full = 0;
  double roi_fraction = 0;              // windowed frames / all frames
  std::uint64_t roi_engagements = 0;     // track starts followed by windowed readout
  int roi_engage_frames_max = 0;         // most frames from a track start to windowed readout
  std::uint64_t triggers_processed = 0;  // by the tracker
  std::uint64_t triggers_partial = 0;    // without every camera's frame
  std::uint64_t frames_paired = 0;       // frames in processed triggers
  std::uint64_t frames_detected = 0;     // frames the detector ran on (complete ones)
  std::uint64_t frames_late = 0;         // arrived after their trigger was processed
  std::uint64_t frames_pairing_overflow = 0;  // dropped unprocessed: more triggers pending than the pairing holds
  std::uint64_t camera_underruns = 0;    // a trigger found no free buffer
  std::uint64_t camera_drops = 0;        // lost by the camera itself
  std::uint64_t discarded_at_stop = 0;   // still in transfer when the run stopped
  std::uint64_t transport_lost = 0;      // shm ring or worker queue full
  // The cameras' stream statistics summed, as the shm segments' counters show them.
  camera::CameraCounters stream;
  // Frames against the trigger source's events (0 when the cell has no source).
  bool trigger_source = false;
  std::uint64_t trigger_events_matched = 0, trigger_events_matched_late = 0, triggers_without_event = 0, trigger_events_without_frames = 0,
                trigger_time_mismatches = 0;
  // setpoints: can — what the CAN sink saw, and what the robot reports over the bus.
  bool robot_over_can = false;
  std::uint64_t can_sent = 0, can_queue_full = 0, can_replaced = 0, can_failed = 0, can_expired = 0, can_heartbeats = 0;
  std::uint64_t can_robot_status = 0, can_robot_status_rejected = 0, can_error_frames = 0;
  int robot_reported_throws = 0, robot_reported_catches = 0;  // modulo 64, as on the bus
  StageSummary trigger_to_can_tx;  // frame trigger -> the setpoint frame's software TX stamp
  StageSummary complete_to_worker, complete_to_detection, detection_to_track, track_to_setpoint, complete_to_setpoint,
      complete_to_setpoint_roi, trigger_to_setpoint;
};

StageSummary summarise(const rt::LatencyHistogram& h);

// One line (no newline) for the live status.
std::string format_status_line(double seconds, int throws, int catches, const rt::PipelineCounters& c,
                               std::uint64_t dropped, double p50_us, double p99_us);
std::string format_summary(const RunSummary& s);
Result<void> write_summary_json(const std::filesystem::path& file, const RunSummary& s);

}  // namespace dartcatch::tools
