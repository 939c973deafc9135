#pragma once
// Everything one AravisCamera shares between its threads:
//   caller (capture thread)  queue_buffer, wait_frame, request_window      hot path
//   Aravis's stream thread   stream_callback: buffer done -> frame          hot path
//   control thread           windows, liveness probe, loss and reconnection set-up work
//   trigger thread           TriggerSoftware at the timeline's times (Software source only)
// Buffers move between owners through one atomic word each (BufferSlot::where); the stream
// object is replaced only by the control thread, after it has closed the gate (stream_open)
// and seen no caller inside queue_buffer (pushers == 0). No lock is taken per frame: the mutex
// only keeps the trigger thread off the camera while the control thread replaces it.
#include <arv.h>

#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "dartcatch/drivers/aravis/aravis_camera.hpp"
#include "dartcatch/drivers/camera/timestamp_mapper.hpp"
#include "dartcatch/drivers/spsc_queue.hpp"

namespace dartcatch::aravis {

namespace detail {

enum Where : std::uint8_t {
  kCaller = 0,     // the caller's (never queued, or delivered and taken)
  kParked = 1,     // queued by the caller, held by the driver while no stream is open
  kInStream = 2,   // pushed into the Aravis stream
  kDelivered = 3,  // filled and handed to the caller
};

struct BufferSlot {
  ArvBuffer* wrapper = nullptr;  // our reference; the stream holds another while it has it
  std::uint8_t* data = nullptr;
  std::size_t capacity = 0;
  std::atomic<std::uint8_t> where{kCaller};
};

// Windows travel between threads as one word: x, y, width, height, 16 bits each.
std::uint64_t pack(const SensorWindow& w);
SensorWindow unpack(std::uint64_t bits);

std::int64_t now_ns();
// CLOCK_MONOTONIC - CLOCK_REALTIME now (two vDSO reads, no system call): follows clock steps.
std::int64_t monotonic_minus_realtime_ns();
void futex_wait(std::atomic<std::uint32_t>& word, std::uint32_t expected, std::int64_t timeout_ns);
void futex_wake(std::atomic<std::uint32_t>& word);

}  // namespace detail

struct AravisCamera::State {
  explicit State(const AravisCameraConfig& c)
      : config(c), slots(std::make_unique<detail::BufferSlot[]>(c.max_buffers)),
        delivered(c.max_buffers), mapper(c.timeline) {}

  AravisCameraConfig config;
  camera::CameraInfo info;
  std::string who;             // "camera cam0 (Aravis-Fake-DC0)"
  std::string device_id;       // what reconnection opens
  int origin_x = 0, origin_y = 0;
  int offset_step_x = 2, offset_step_y = 2, width_step = 1, height_step = 1;
  double ns_per_tick = 1.0;
  std::string exposure_feature, gain_feature;
  bool is_gv = false;

  // The connection: replaced by the control thread only (set-up: open(), start(), stop()).
  ArvCamera* camera = nullptr;
  ArvStream* stream = nullptr;
  gulong lost_signal = 0;
  std::mutex camera_mutex;  // control thread vs trigger thread; never on the hot path
  std::atomic<bool> stream_open{false};
  std::atomic<int> pushers{0};
  std::atomic<bool> connected{false};
  std::atomic<bool> control_lost{false};  // set by Aravis's heartbeat thread

  std::unique_ptr<detail::BufferSlot[]> slots;
  dartcatch::detail::SpscQueue<camera::CapturedFrame> delivered;  // stream thread -> wait_frame
  camera::FrameHandler* handler = nullptr;

  // Stream thread only.
  camera::TimestampMapper mapper;
  std::int64_t last_sequence = -1;
  std::uint64_t underruns_at_last_frame = 0;

  std::atomic<std::uint64_t> frames{0}, incomplete{0}, underruns{0}, underrun_packets{0}, sensor_drops{0}, window_changes{0},
      discarded{0}, status_missing_packets{0}, status_timeout{0}, status_other{0}, control_lost_count{0},
      reconnects{0}, triggers_sent{0}, triggers_skipped{0}, frames_unplaced{0}, missing_packets{0}, resent_packets{0};
  // Stream statistics of closed streams, plus the open one's when it closes. The live figures
  // (underrun_packets, missing_packets, resent_packets) are these plus the open stream's.
  std::atomic<std::uint64_t> missing_packets_base{0}, timeouts_base{0}, resent_base{0}, underruns_base{0};
  std::atomic<std::int64_t> last_done{-1};
  std::atomic<std::int64_t> clock_offset{0};
  std::atomic<bool> timestamps_locked{false};

  std::atomic<std::uint64_t> window_request{0};
  std::atomic<std::uint64_t> window_applied{0};
  std::atomic<std::uint32_t> control_word{0};   // wakes the control thread
  std::atomic<std::uint32_t> delivery_word{0};  // wakes wait_frame
  std::atomic<bool> stop_requested{false};
  std::atomic<bool> running{false};
  std::atomic<bool> realtime_refused{false};
  std::thread control, trigger;

  void say(const std::string& what) const {
    if (config.on_event) config.on_event(what);
  }

  // Set-up (connection.cpp).
  Result<void> connect();                 // open + configure + region; no stream yet
  Result<void> open_stream();             // stream, buffers in, acquisition on
  void close_stream(bool camera_answers);  // acquisition off (if it answers), stream gone
  void disconnect();                       // camera object gone
  Result<void> apply_region(const SensorWindow& window, bool restart);

  // Threads (control.cpp, stream.cpp).
  void control_loop();
  void trigger_loop();
  void lose(const std::string& reason);
  void on_buffer_done(ArvBuffer* buffer);
  void push_parked();
  bool push_slot(std::uint32_t id);  // kParked -> kInStream
};

}  // namespace dartcatch::aravis
