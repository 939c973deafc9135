#pragma once
// Device clock -> host CLOCK_MONOTONIC from ping exchanges. One exchange: the host reads its clock
// (t_send), asks the device for its time, and reads its clock again (t_recv). The device stamped
// somewhere between the two, so t_send <= true host time of the stamp <= t_recv: the midpoint is
// off by at most half the round trip. Outliers are exchanges delayed on the way (a busy bus, a
// descheduled thread): their round trip is long, or their midpoint sits off the line.
//
// The fit, over the newest kCapacity exchanges:
//   1. round-trip gate: keep exchanges with rtt <= max(2 * median rtt, min rtt + 50 us);
//   2. least squares of y = midpoint - device against x = device, weighted 1 / h_i^2 with h_i =
//      half of exchange i's round trip (a line once the exchanges span min_window_ns, an offset
//      before that), iterated with residuals beyond max(4 * 1.4826 * MAD, 10 us) rejected, until
//      the kept set stops changing;
//   3. bounds that follow from causality alone (exchange i's midpoint errs by at most h_i): the
//      fitted line is within the weighted mean of h_i of the truth at the kept exchanges'
//      weighted centroid, and its slope within sum w_i |x_i - mean| h_i / sum w_i (x_i - mean)^2.
// Fixed capacity, no allocation: add() may run on the driver's event thread.
#include <array>
#include <cstddef>
#include <cstdint>

namespace dartcatch::firmware_host {

struct PingExchange {
  std::int64_t host_send_ns = 0;
  std::int64_t host_recv_ns = 0;
  std::int64_t device_ns = 0;
};

struct ClockFit {
  bool valid = false;        // at least one exchange kept: to_host() means something
  bool converged = false;    // a line over >= min_pings kept exchanges spanning >= min_window_ns
  bool drift_fitted = false;
  std::uint32_t exchanges = 0;  // in the window
  std::uint32_t kept = 0;
  std::uint32_t outliers = 0;
  double offset_ns = 0.0;   // host = device * (1 + drift) + offset
  double drift = 0.0;       // fraction (1e-6 = 1 ppm)
  double residual_ns = 0.0; // RMS of kept exchanges around the line, weighted as the fit
  double offset_bound_ns = 0.0;  // at the centroid (centre_device_ns)
  double drift_bound = 0.0;      // fraction; 0 when drift is not fitted
  std::int64_t centre_device_ns = 0;
  std::int64_t window_ns = 0;    // device-time span of the kept exchanges
  std::int64_t min_round_trip_ns = 0;
  std::int64_t max_kept_round_trip_ns = 0;

  // The host time of a device time. Precise for large clocks: works relative to the centroid.
  std::int64_t to_host(std::int64_t device_ns) const;

  // Internal form: host - device = a + b * (device - centre_device_ns).
  double a = 0.0;
  double b = 0.0;
};

struct ClockSyncOptions {
  std::uint32_t min_pings = 8;
  std::int64_t min_window_ns = 2'000'000'000;
  std::int64_t rtt_slack_ns = 50'000;
  double residual_floor_ns = 10'000.0;
};

class ClockSync {
 public:
  static constexpr std::size_t kCapacity = 128;

  explicit ClockSync(const ClockSyncOptions& options = {}) : options_(options) {}

  void add(const PingExchange& exchange);  // refits
  void reset();
  const ClockFit& fit() const { return fit_; }
  std::size_t size() const { return count_; }

 private:
  void refit();

  ClockSyncOptions options_;
  std::array<PingExchange, kCapacity> ring_{};
  std::size_t next_ = 0;
  std::size_t count_ = 0;
  ClockFit fit_{};
};

}  // namespace dartcatch::firmware_host
