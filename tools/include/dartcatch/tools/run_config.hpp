#pragma once
// What `dartcatch run` runs: backends, the simulated cell, the pipeline's stages and threads.
// Read from a configuration file (docs/configuration.md); every key has a default, so no file
// means the embedded default: a simulated stereo cell with a simulated robot.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "dartcatch/drivers/can/protocol.hpp"
#include "dartcatch/drivers/error.hpp"
#include "dartcatch/drivers/sim/scene.hpp"
#include "dartcatch/drivers/sim/sim_robot.hpp"
#include "dartcatch/rt/pipeline/live_config.hpp"

namespace dartcatch::tools {

struct SimCellConfig {
  sim::SceneConfig scene = default_live_scene();
  double late_probability = 0.0;  // per frame: delivered late (tests the pairing wait)
  std::int64_t late_ns = 20'000'000;
  double link_bits_per_s = 1e9;
  // A recorded trigger log (docs/trigger.md "Trigger log") to replay instead of the simulated
  // trigger clock: the cameras expose at its times, its events are the trigger source's.
  std::string trigger_log;
  // The simulated cameras' sensor threads stand in for camera hardware, and the frame handler
  // publishes from them: above the capture threads, so no pipeline thread delays a frame.
  rt::ThreadPlacement sensor_thread{"dc-sensor", 85, {}};

  static sim::SceneConfig default_live_scene() {
    sim::SceneConfig s;
    s.fps = 100.0;
    s.throws = 0;  // 0: as many as fit the run's duration
    s.gap_between_throws_s = 1.0;
    return s;
  }
};

// `cameras: aravis` (GigE Vision / USB3 Vision cameras through Aravis) and `cameras:
// aravis-fake` (two simulated GigE cameras serving the simulated scene, on 127.0.0.1 and
// 127.0.0.2 in a private network namespace): docs/cameras.md.
struct AravisRunConfig {
  std::string camera0 = "127.0.0.1";  // device id, serial number or IP address
  std::string camera1 = "127.0.0.2";
  std::string pixel_format = "BayerRG8";
  double exposure_us = 1000.0;
  double gain = 0.0;
  int packet_size = 8000;     // GevSCPSPacketSize, bytes; 0: leave as the camera has it
  double frame_rate = 0.0;    // AcquisitionFrameRate; 0: leave (triggered cameras)
  std::string trigger_source = "Line0";          // Line0, Line1, ... or Software (the driver fires at sim.fps)
  std::string trigger_activation = "RisingEdge";  // "": leave as the camera has it
  std::string clock = "own";  // "own" (learnt from arrivals and triggers) or "host_realtime" (PTP-synchronised)
  int socket_buffer_bytes = 4 << 20;
  std::int64_t frame_retention_ns = 30'000'000;
  std::int64_t reconnect_interval_ns = 500'000'000;
  rt::ThreadPlacement stream_thread{"arv-stream", 86, {}};  // Aravis's receive thread, runs the frame handler
};

// The CAN setpoint sink (setpoints: can) and the robot simulator on the other end of the bus
// (docs/can-protocol.md).
struct CanRunConfig {
  std::string interface = "can0";
  bool fd = false;                      // setpoints as 16-byte CAN FD frames
  can::ProtocolIds ids;
  double heartbeat_hz = 10.0;
  double robot_status_hz = 50.0;        // what `dartcatch robot-sim` sends
  std::int64_t robot_timeout_ns = 500'000'000;
  std::int64_t reopen_ns = 1'000'000'000;  // retry a missing or vanished interface
  std::int64_t resend_ns = 1'000'000;      // retry a setpoint the full TX queue refused
  int send_buffer_bytes = 0;            // SO_SNDBUF; 0 = the kernel's default
};

// The trigger line's source (docs/trigger.md). `sim`: the simulated line (simulated cameras, and
// aravis-fake's Line0) or, with real cameras, the driver's Software trigger at sim.fps; `gpio`,
// `usb`: a hardware source pulsing the real cameras' trigger inputs at sim.fps, whose events
// number and time the frames.
struct TriggerRunConfig {
  std::string source = "sim";
  double pulse_width_us = 100.0;
  std::string gpio_chip, gpio_output_line, gpio_input_line;
  int gpio_priority = 0;
  std::string usb_vid_pid = "1209:0001";
  std::string usb_serial;
  double usb_ping_rate_hz = 10.0;
};

struct RunConfig {
  std::string cameras = "sim";        // "sim", "aravis" or "aravis-fake"
  std::string setpoints = "sim-robot";  // "sim-robot" (in-process simulated robot) or "can"
  double duration_s = 0.0;            // 0: until SIGINT/SIGTERM
  SimCellConfig sim;
  AravisRunConfig aravis;
  sim::RobotConfig robot;
  rt::ThreadPlacement robot_thread{"dc-robot", 0, {}};
  CanRunConfig can;
  rt::ThreadPlacement can_thread{"dc-can", 0, {}};
  // Drains the trigger source into the pipeline's trigger log every 0.5 ms (docs/trigger.md).
  rt::ThreadPlacement trigger_thread{"dc-trigger", 60, {}};
  TriggerRunConfig trigger;
  rt::LivePipelineConfig pipeline;
  double status_interval_s = 1.0;     // live status line period
};

// Reads FILE over the defaults. Unknown keys, wrong types and out-of-range values are errors
// naming the file, line and key.
Result<RunConfig> load_run_config(const std::filesystem::path& file);
// Checks a configuration however it was made (also used for the defaults and the command
// line's overrides); the message names the key.
Result<void> validate_run_config(const RunConfig& config);
// The configuration as a file load_run_config reads back to the same values (for --print-config).
std::string format_run_config(const RunConfig& config);
// Every key the file may hold, dotted ("sim.fps", "robot.thread.priority"), in file order (for
// the documentation and the tests that keep it and deploy/dartcatch.yaml complete).
std::vector<std::string> run_config_keys();

}  // namespace dartcatch::tools
