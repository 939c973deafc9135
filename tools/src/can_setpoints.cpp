#include "can_setpoints.hpp"

#include <algorithm>
#include <cmath>

#include "dartcatch/rt/runtime/realtime.hpp"

namespace dartcatch::tools {

can::CanSinkConfig can_sink_config(const RunConfig& config, std::int64_t sim_epoch_ns) {
  can::CanSinkConfig c;
  c.interface = config.can.interface;
  c.ids = config.can.ids;
  c.fd = config.can.fd;
  c.heartbeat_period_ns = static_cast<std::int64_t>(std::llround(1e9 / config.can.heartbeat_hz));
  c.robot_timeout_ns = config.can.robot_timeout_ns;
  c.reopen_period_ns = config.can.reopen_ns;
  c.resend_period_ns = config.can.resend_ns;
  c.send_buffer_bytes = config.can.send_buffer_bytes;
  c.sim_clock = config.cameras == "sim";
  c.sim_epoch_ns = sim_epoch_ns;
  c.sim_seed = config.sim.scene.seed;
  const rt::ThreadPlacement placement = config.can_thread;
  c.on_thread_start = [placement] { (void)rt::place_this_thread(placement); };
  return c;
}

StageSummary summarise_ns(std::vector<std::int64_t> samples) {
  StageSummary s;
  s.count = samples.size();
  if (samples.empty()) return s;
  std::sort(samples.begin(), samples.end());
  const auto at = [&](double q) {
    const auto i = static_cast<std::size_t>(std::ceil(q * static_cast<double>(samples.size()))) - 1;
    return 1e-3 * static_cast<double>(samples[std::min(i, samples.size() - 1)]);
  };
  s.median_us = at(0.5);
  s.p99_us = at(0.99);
  s.max_us = 1e-3 * static_cast<double>(samples.back());
  return s;
}

}  // namespace dartcatch::tools
