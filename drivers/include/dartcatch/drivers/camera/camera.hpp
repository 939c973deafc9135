#pragma once
// The camera driver interface: what the capture stage needs from any camera (simulated, Aravis
// GigE/USB3 Vision). Buffers are the caller's memory — slots of the shm frame pool — so a frame
// lands where the detector reads it, without a copy. Set-up calls (start/stop) may block and
// return errors; the per-frame calls (queue_buffer, wait_frame, request_window, counters) are
// hot path: no allocation, no lock, no exception.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

#include "dartcatch/drivers/error.hpp"
#include "dartcatch/drivers/sensor_window.hpp"

namespace dartcatch::camera {

// Memory the camera may fill with one frame. `id` is the owner's (the pool slot index); the
// camera hands it back unchanged with the frame.
struct FrameBuffer {
  std::uint8_t* data = nullptr;
  std::size_t capacity = 0;
  std::uint32_t id = 0;
};

enum class FrameStatus : std::uint8_t {
  complete,    // every byte arrived
  incomplete,  // missing packets / truncated transfer: pixels not to be trusted
};

// A filled buffer. Pixels are BayerRG8 in sensor phase, row-major with stride window.width.
struct CapturedFrame {
  std::uint32_t buffer_id = 0;
  std::int64_t trigger_sequence = 0;   // which hardware trigger exposed it
  std::int64_t trigger_ns = 0;         // host CLOCK_MONOTONIC time of that trigger
  std::int64_t exposure_start_ns = 0;  // host CLOCK_MONOTONIC
  std::int64_t exposure_ns = 0;
  std::int64_t complete_ns = 0;        // host CLOCK_MONOTONIC when the last byte was in memory
  SensorWindow window;                 // what was actually read out
  std::uint32_t bytes = 0;             // payload bytes written (window.width * window.height)
  FrameStatus status = FrameStatus::complete;
};

// Monotonic counters since start(); read from any thread.
struct CameraCounters {
  std::uint64_t frames = 0;          // delivered (complete or incomplete)
  std::uint64_t incomplete = 0;      // delivered with status incomplete
  std::uint64_t underruns = 0;       // a trigger found no queued buffer: that frame is lost
  std::uint64_t sensor_drops = 0;    // the camera lost the frame itself (never delivered)
  std::uint64_t window_changes = 0;  // readout windows applied
  std::uint64_t discarded_at_stop = 0;  // exposed but still in transfer when stop() came
  // Transport statistics of cameras with a packet stream (GigE/USB3 Vision; 0 where none).
  std::uint64_t incomplete_missing_packets = 0;  // of `incomplete`: packets missing
  std::uint64_t incomplete_timeouts = 0;         // of `incomplete`: closed by the frame timeout
  std::uint64_t missing_packets = 0;             // packets never received, after resends
  std::uint64_t resent_packets = 0;              // packets asked for again
  std::uint64_t underrun_packets = 0;            // packets that met no queued buffer
  std::uint64_t control_lost = 0;                // times the camera stopped answering
  std::uint64_t reconnects = 0;                  // times it came back and streams again

  // Sums (several cameras' counters into one).
  CameraCounters& operator+=(const CameraCounters& o) {
    frames += o.frames;
    incomplete += o.incomplete;
    underruns += o.underruns;
    sensor_drops += o.sensor_drops;
    window_changes += o.window_changes;
    discarded_at_stop += o.discarded_at_stop;
    incomplete_missing_packets += o.incomplete_missing_packets;
    incomplete_timeouts += o.incomplete_timeouts;
    missing_packets += o.missing_packets;
    resent_packets += o.resent_packets;
    underrun_packets += o.underrun_packets;
    control_lost += o.control_lost;
    reconnects += o.reconnects;
    return *this;
  }
};

struct CameraInfo {
  std::string name;       // "sim0", or model + serial
  int sensor_width = 0;
  int sensor_height = 0;
};

// Receives each filled buffer on the camera's own delivery thread (the simulated camera's sensor
// thread, Aravis's stream thread) the moment it is complete, so the frame is published from
// there without waking another thread first. Hot path: no allocation, no lock, no exception,
// no sleep; it runs inside the camera's timing.
class FrameHandler {
 public:
  virtual void on_frame(const CapturedFrame& frame) noexcept = 0;

 protected:
  ~FrameHandler() = default;
};

class Camera {
 public:
  virtual ~Camera() = default;

  virtual const CameraInfo& info() const = 0;

  // Set-up (not hot path). start() begins exposing on triggers; stop() ends it and waits for
  // the camera's own threads; buffers still queued are returned by take_back_buffer().
  virtual Result<void> start() = 0;
  virtual void stop() = 0;
  // Set-up, before start(): hand every frame to `handler` on the camera's thread instead of
  // queueing it for wait_frame (nullptr, the default: wait_frame). The handler must outlive
  // stop().
  virtual void set_frame_handler(FrameHandler* handler) = 0;

  // Hot path, capture thread. Gives the camera an empty buffer; false when its queue is full
  // (the buffer stays the caller's).
  virtual bool queue_buffer(const FrameBuffer& buffer) = 0;
  // Waits up to timeout_ns for the next filled buffer (the capture thread's wait for work);
  // never returns a frame when a frame handler is set.
  virtual std::optional<CapturedFrame> wait_frame(std::int64_t timeout_ns) = 0;
  // After stop(): one buffer queued but never filled, until none is left.
  virtual std::optional<FrameBuffer> take_back_buffer() = 0;

  // Hot path, any thread: read `window` (sensor coordinates, even offsets, clipped to the
  // sensor by the caller) from the next trigger on. False when the camera cannot (then it keeps
  // reading what it read).
  virtual bool request_window(const SensorWindow& window) = 0;

  virtual CameraCounters counters() const = 0;
};

}  // namespace dartcatch::camera
