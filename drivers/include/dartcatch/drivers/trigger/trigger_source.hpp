#pragma once
// The trigger source interface: whatever makes the cell's one hardware pulse that exposes every
// camera, and says when it happened in host CLOCK_MONOTONIC. Backends: the simulated cell's
// trigger clock, a GPIO output line (libgpiod; optionally read back on an input line for the
// kernel's edge timestamps), the USB trigger controller (firmware_host/, libusb), and a replay
// of a recorded trigger log. rt/ pairs frames with these events by sequence and time and takes
// the filter's time steps from them (docs/trigger.md).
//
// Set-up calls (start/stop) may block and return errors. poll_event() and status() are hot
// path: no allocation, no lock, no exception, no sleep.
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

#include "dartcatch/drivers/error.hpp"

namespace dartcatch::trigger {

inline constexpr std::size_t kMaxTriggerOutputs = 4;

// One output of the trigger generator (a GPIO line, a controller's output pin). Its pulse starts
// `offset_ns` after the trigger's nominal time and lasts `width_ns` (0: the settings' width).
struct TriggerOutput {
  bool enabled = false;
  std::int64_t offset_ns = 0;
  std::int64_t width_ns = 0;
};

struct TriggerSettings {
  double rate_hz = 100.0;
  std::int64_t pulse_width_ns = 100'000;
  std::uint64_t count = 0;  // pulses to make, then stop by itself; 0: until stop()
  std::array<TriggerOutput, kMaxTriggerOutputs> outputs{{{true, 0, 0}, {}, {}, {}}};
};

enum class TriggerSourceKind : std::uint8_t { simulated, gpio, usb_controller, replay };

// How the event's host time was obtained, best last.
enum class TimestampQuality : std::uint8_t {
  scheduled,       // the time the host meant to make the pulse (no read-back)
  device_mapped,   // the controller's own timestamp, mapped to host time by the clock-sync fit
  measured_edge,   // the kernel's timestamp of the pulse's edge read back on an input line
};

struct TriggerEvent {
  std::int64_t sequence = 0;        // 0, 1, 2, ... from start(); a gap means pulses were lost
  std::int64_t host_ns = 0;         // host CLOCK_MONOTONIC of the trigger (output 0's rising edge)
  std::int64_t uncertainty_ns = 0;  // one sigma of host_ns (mapping residual, edge jitter, ...)
  std::int64_t device_ns = -1;      // the controller's own clock, where there is one (-1: none)
  TriggerSourceKind source = TriggerSourceKind::simulated;
  TimestampQuality quality = TimestampQuality::scheduled;
};

enum class TriggerState : std::uint8_t {
  stopped,
  running,
  disconnected,  // the device went away; the source is trying to get it back
  failed,        // gave up; see TriggerStatus::last_error
};

// Device clock -> host clock mapping, for sources that timestamp in their own clock.
struct ClockSyncStatus {
  bool converged = false;
  std::uint32_t pings = 0;              // exchanges in the fit
  std::uint32_t outliers = 0;           // exchanges the fit rejected
  double offset_ns = 0.0;               // host = device * (1 + drift_ppm * 1e-6) + offset, at the fit's origin
  double drift_ppm = 0.0;
  double residual_ns = 0.0;             // RMS of the accepted exchanges around the fit
  std::int64_t last_ping_round_trip_ns = 0;
  // Bounds that follow from causality (the device stamped between the host's send and receive):
  // |mapped - true| for device times within the fit's window, and |fitted - true drift|. 0: none yet.
  double mapping_bound_ns = 0.0;
  double drift_bound_ppm = 0.0;
};

// Monotonic since the source was created.
struct TriggerCounters {
  std::uint64_t events = 0;             // handed to poll_event()
  std::uint64_t overflow_dropped = 0;   // the reader was too slow: events lost before poll_event
  std::uint64_t sequence_gaps = 0;      // pulses the source itself reports lost (gaps in sequence)
  std::uint64_t late_pulses = 0;        // pulses made later than scheduled by more than half a period
  std::uint64_t disconnects = 0;
  std::uint64_t reconnects = 0;
};

struct TriggerStatus {
  TriggerState state = TriggerState::stopped;
  TriggerCounters counters;
  std::optional<ClockSyncStatus> clock_sync;  // sources with their own clock
  // Short, static-lifetime description of the last fault ("" when none); never allocates.
  const char* last_error = "";
};

class TriggerSource {
 public:
  virtual ~TriggerSource() = default;

  // "gpio gpiochip0:12", "usb 1209:dc01 serial DC0001", "sim 100 Hz"
  virtual const std::string& name() const = 0;
  virtual TriggerSourceKind kind() const = 0;

  // Set-up. A bad setting (rate, width, an output the source does not have) is an error that
  // names it; so is a device that is missing or busy.
  virtual Result<void> start(const TriggerSettings& settings) = 0;
  virtual void stop() = 0;

  // Hot path, one consumer thread: the next event, oldest first; false when none is waiting.
  virtual bool poll_event(TriggerEvent& out) = 0;
  virtual TriggerStatus status() const = 0;
};

const char* to_string(TriggerSourceKind kind);
const char* to_string(TimestampQuality quality);
const char* to_string(TriggerState state);

// Checks settings every backend must refuse: rate not finite or <= 0, width <= 0 or not shorter
// than the period, no enabled output, an output whose pulse does not end within the period.
Result<void> validate(const TriggerSettings& settings);

}  // namespace dartcatch::trigger
