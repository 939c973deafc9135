#include "dartcatch/firmware_host/clock_sync.hpp"

#include <algorithm>
#include <cmath>

namespace dartcatch::firmware_host {

std::int64_t ClockFit::to_host(std::int64_t device_ns) const {
  const double x = static_cast<double>(device_ns - centre_device_ns);
  return device_ns + static_cast<std::int64_t>(std::llround(a + b * x));
}

void ClockSync::reset() {
  next_ = 0;
  count_ = 0;
  fit_ = ClockFit{};
}

void ClockSync::add(const PingExchange& exchange) {
  ring_[next_] = exchange;
  next_ = (next_ + 1) % kCapacity;
  count_ = std::min(count_ + 1, kCapacity);
  refit();
}

namespace {

template <typename T, std::size_t N>
T median_of(std::array<T, N>& values, std::size_t n) {
  std::sort(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(n));
  return n % 2 == 1 ? values[n / 2] : static_cast<T>((values[n / 2 - 1] + values[n / 2]) / 2);
}

}  // namespace

void ClockSync::refit() {
  constexpr std::size_t N = kCapacity;
  const std::size_t n = count_;
  ClockFit f;
  f.exchanges = static_cast<std::uint32_t>(n);
  if (n == 0) {
    fit_ = f;
    return;
  }
  // 1. Round-trip gate.
  std::array<std::int64_t, N> rtt{};
  std::array<std::int64_t, N> sorted{};
  for (std::size_t i = 0; i < n; ++i) rtt[i] = sorted[i] = ring_[i].host_recv_ns - ring_[i].host_send_ns;
  const std::int64_t median_rtt = median_of(sorted, n);
  const std::int64_t min_rtt = sorted[0];
  const std::int64_t gate = std::max(2 * median_rtt, min_rtt + options_.rtt_slack_ns);
  f.min_round_trip_ns = min_rtt;

  // Device times relative to the newest exchange's, so the sums stay small.
  const std::int64_t ref = ring_[(next_ + N - 1) % N].device_ns;
  std::array<double, N> x{};
  std::array<double, N> y{};
  std::array<bool, N> keep{};
  for (std::size_t i = 0; i < n; ++i) {
    x[i] = static_cast<double>(ring_[i].device_ns - ref);
    const std::int64_t mid = ring_[i].host_send_ns + rtt[i] / 2;
    y[i] = static_cast<double>(mid - ring_[i].device_ns);
    keep[i] = rtt[i] >= 0 && rtt[i] <= gate;
  }

  // 2. Weighted least squares, w_i = 1 / h_i^2 with h_i = half of exchange i's round trip (the
  // bound on its midpoint's error): the quick exchanges, the most symmetric ones, carry the fit.
  // Residual rejection until the kept set is stable.
  std::array<double, N> w{};
  for (std::size_t i = 0; i < n; ++i) {
    const double h = std::max(static_cast<double>(rtt[i]) / 2.0, 1000.0);
    w[i] = 1.0 / (h * h);
  }
  double a = 0.0, b = 0.0, xm = 0.0;
  bool line = false;
  for (int iteration = 0; iteration < 8; ++iteration) {
    std::size_t k = 0;
    double sw = 0.0, sx = 0.0, sy = 0.0, xmin = 0.0, xmax = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      if (!keep[i]) continue;
      if (k == 0 || x[i] < xmin) xmin = x[i];
      if (k == 0 || x[i] > xmax) xmax = x[i];
      sw += w[i];
      sx += w[i] * x[i];
      sy += w[i] * y[i];
      ++k;
    }
    if (k == 0) break;
    xm = sx / sw;
    const double ym = sy / sw;
    line = k >= 2 && (xmax - xmin) >= static_cast<double>(options_.min_window_ns);
    double sxx = 0.0, sxy = 0.0;
    if (line) {
      for (std::size_t i = 0; i < n; ++i) {
        if (!keep[i]) continue;
        sxx += w[i] * (x[i] - xm) * (x[i] - xm);
        sxy += w[i] * (x[i] - xm) * (y[i] - ym);
      }
      line = sxx > 0.0;
    }
    b = line ? sxy / sxx : 0.0;
    a = ym;  // at x = xm
    std::array<double, N> abs_res{};
    std::size_t m = 0;
    for (std::size_t i = 0; i < n; ++i)
      if (keep[i]) abs_res[m++] = std::fabs(y[i] - (a + b * (x[i] - xm)));
    const double mad = median_of(abs_res, m);
    const double limit = std::max(4.0 * 1.4826 * mad, options_.residual_floor_ns);
    bool changed = false;
    for (std::size_t i = 0; i < n; ++i) {
      if (!keep[i]) continue;
      if (std::fabs(y[i] - (a + b * (x[i] - xm))) > limit) {
        keep[i] = false;
        changed = true;
      }
    }
    if (!changed) break;
  }

  // 3. Statistics and causal bounds over the kept set. The line's error is the weighted fit of
  // the midpoints' errors e_i, |e_i| <= h_i: at the weighted centroid it is their weighted mean,
  // its slope sum w_i (x_i - mean) e_i / sum w_i (x_i - mean)^2.
  std::size_t k = 0;
  double ss = 0.0, sw = 0.0, swh = 0.0, swxh = 0.0, swxx = 0.0, xmin = 0.0, xmax = 0.0;
  std::int64_t max_rtt = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!keep[i]) continue;
    const double r = y[i] - (a + b * (x[i] - xm));
    const double h = static_cast<double>(rtt[i]) / 2.0;
    ss += w[i] * r * r;
    sw += w[i];
    swh += w[i] * h;
    swxh += w[i] * std::fabs(x[i] - xm) * h;
    swxx += w[i] * (x[i] - xm) * (x[i] - xm);
    if (k == 0 || x[i] < xmin) xmin = x[i];
    if (k == 0 || x[i] > xmax) xmax = x[i];
    max_rtt = std::max(max_rtt, rtt[i]);
    ++k;
  }
  f.kept = static_cast<std::uint32_t>(k);
  f.outliers = static_cast<std::uint32_t>(n - k);
  if (k == 0) {
    fit_ = f;
    return;
  }
  f.valid = true;
  f.drift_fitted = line;
  f.centre_device_ns = ref + static_cast<std::int64_t>(std::llround(xm));
  f.a = a + b * (static_cast<double>(f.centre_device_ns - ref) - xm);  // the same line, at the rounded centre
  f.b = b;
  f.drift = b;
  f.offset_ns = f.a - b * static_cast<double>(f.centre_device_ns);
  f.residual_ns = std::sqrt(ss / sw);  // weighted like the fit: the scatter of the exchanges it rests on
  f.max_kept_round_trip_ns = max_rtt;
  f.offset_bound_ns = swh / sw;
  f.drift_bound = line && swxx > 0.0 ? swxh / swxx : 0.0;
  f.window_ns = static_cast<std::int64_t>(xmax - xmin);
  f.converged = line && k >= options_.min_pings;
  fit_ = f;
}

}  // namespace dartcatch::firmware_host
