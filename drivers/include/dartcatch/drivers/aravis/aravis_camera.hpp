#pragma once
// The Aravis backend of the camera driver interface: GigE Vision and USB3 Vision cameras
// (docs/cameras.md). Stream buffers are the caller's memory (shm pool slots) wrapped once per
// slot, so Aravis's receive thread writes the pixels where the detector reads them. Frames are
// handed over on Aravis's stream thread (frame handler, or a lock-free queue for wait_frame);
// ROI moves, size changes (stop/start) and reconnection after a lost camera run on the driver's
// own control thread, never on the caller's. No Aravis type appears here: drivers/ users (and
// rt/, which must not know Aravis) see only camera::Camera.
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "dartcatch/drivers/camera/camera.hpp"
#include "dartcatch/drivers/camera/trigger_timeline.hpp"
#include "dartcatch/drivers/error.hpp"

namespace dartcatch::aravis {

enum class ResizeMode : std::uint8_t {
  restart,  // AcquisitionStop, Width/Height, AcquisitionStart (what GenICam guarantees)
  live,     // Width/Height written while streaming (cameras that allow it; the GV simulator
            // does up to the size acquisition started with)
};

// Where the camera's timestamps come from (docs/cameras.md, "Timestamps and triggers").
enum class CameraClock : std::uint8_t {
  own,            // the camera's free-running counter: the offset to the host is learnt from arrivals and triggers
  host_realtime,  // synchronised to the host's CLOCK_REALTIME (PTP-locked camera, host on the same grandmaster
                  // through phc2sys; the simulated GigE camera): each frame is placed by its own timestamp
};

struct AravisCameraConfig {
  std::string name = "cam0";  // in messages and CameraInfo
  std::string id;             // Aravis device id ("Aravis-Fake-DC0"), serial number or IP address
  // The part of the sensor the cell uses, from (0, 0): the calibration's image size. 0: the
  // camera's maximum (WidthMax/HeightMax).
  int width = 0;
  int height = 0;
  // BayerRG8 or another 8-bit Bayer phase; other phases are read from an odd offset so the
  // detector always sees R at even sensor coordinates (docs/cameras.md, "Bayer phase").
  std::string pixel_format = "BayerRG8";
  double exposure_us = 1000.0;  // ExposureTime (or ExposureTimeAbs)
  double gain = 0.0;            // Gain (or GainRaw), in the camera's units
  int packet_size = 0;          // GevSCPSPacketSize in bytes (GigE only); 0: leave as it is
  double frame_rate = 0.0;      // AcquisitionFrameRate; 0: leave (triggered cameras)
  bool trigger = true;          // TriggerSelector FrameStart, TriggerMode On
  std::string trigger_source = "Line0";            // Line0, Line1, ... or Software
  std::string trigger_activation = "RisingEdge";   // "" : leave as it is
  // Host times of the triggers: gives frames their trigger sequence. With trigger_source
  // Software the driver fires TriggerSoftware at these times itself (the test cell's trigger
  // line). Must outlive the camera.
  const camera::TriggerTimeline* timeline = nullptr;
  std::int64_t first_sequence = 0;   // Software trigger: first and last trigger fired
  std::int64_t last_sequence = -1;   // -1: until stop()
  CameraClock clock = CameraClock::own;
  ResizeMode resize = ResizeMode::restart;
  std::uint32_t max_buffers = 64;    // buffer ids the caller may use: 0 .. max_buffers - 1
  bool packet_socket = false;        // Aravis's packet socket hands data over every few ms
  bool packet_resend = true;
  int socket_buffer_bytes = 0;       // GigE receive socket buffer; 0: Aravis's (one payload)
  std::int64_t frame_retention_ns = 30'000'000;  // an unfinished frame is closed (TIMEOUT) after this
  std::int64_t reconnect_interval_ns = 500'000'000;
  std::int64_t liveness_interval_ns = 250'000'000;  // control thread probes the camera this often
  int stream_priority = 0;  // SCHED_FIFO priority of Aravis's stream thread; 0: leave
  std::function<void()> on_stream_thread_start;      // runs first on the stream thread
  // Control-thread news in words (control lost, reconnected, real-time not permitted). Must be
  // thread-safe; never called on the stream thread per frame.
  std::function<void(const std::string&)> on_event;
};

// What the backend knows beyond CameraCounters.
struct AravisHealth {
  bool connected = false;
  std::uint64_t control_lost = 0;      // times the camera stopped answering
  std::uint64_t reconnects = 0;        // times it came back and streams again
  std::uint64_t missing_packets = 0;   // Aravis stream statistics, summed over connections
  std::uint64_t timeouts = 0;          // frames closed by frame-retention
  std::uint64_t status_missing_packets = 0;  // delivered incomplete, per buffer status
  std::uint64_t status_timeout = 0;
  std::uint64_t status_other = 0;
  std::uint64_t unplaced = 0;          // delivered incomplete: trigger not yet pinned (after a start)
  std::uint64_t resent_packets = 0;
  std::uint64_t underrun_packets = 0;  // Aravis's underrun statistic: packets that found no buffer
  std::uint64_t triggers_sent = 0;     // Software trigger only
  std::uint64_t triggers_skipped = 0;  // while the camera was away
  bool timestamps_locked = false;      // offset pinned by trigger times
  std::int64_t clock_offset_ns = 0;    // host - camera
};

class AravisCamera final : public camera::Camera {
 public:
  // Opens and configures the camera (set-up: blocks on the network). A wrong id, a missing
  // feature or an out-of-range value is an Error naming the camera and the feature.
  static Result<std::unique_ptr<AravisCamera>> open(const AravisCameraConfig& config);
  ~AravisCamera() override;

  const camera::CameraInfo& info() const override;
  Result<void> start() override;
  void stop() override;
  void set_frame_handler(camera::FrameHandler* handler) override;
  bool queue_buffer(const camera::FrameBuffer& buffer) override;
  std::optional<camera::CapturedFrame> wait_frame(std::int64_t timeout_ns) override;
  std::optional<camera::FrameBuffer> take_back_buffer() override;
  bool request_window(const SensorWindow& window) override;
  camera::CameraCounters counters() const override;

  AravisHealth health() const;
  // The last trigger the camera is done with (delivered, or known lost): -1 before the first.
  std::int64_t last_sequence_done() const;
  // Sensor origin on the camera (non-zero for Bayer phases other than RG; docs/cameras.md).
  int origin_x() const;
  int origin_y() const;

  struct State;  // aravis_camera_state.hpp

 private:
  explicit AravisCamera(std::unique_ptr<State> state);
  std::unique_ptr<State> state_;
};

}  // namespace dartcatch::aravis
