// Setpoint sequences compared bit for bit, the first difference in words (live_replay.hpp).
#include <bit>
#include <cstdio>

#include "dartcatch/tools/live_replay.hpp"

namespace dartcatch::tools {

namespace {

std::string text(double v) {
  char s[64];
  std::snprintf(s, sizeof s, "%.17g (%a)", v, v);
  return s;
}
std::string text(std::int64_t v) { return std::to_string(v); }
std::string text(std::uint32_t v) { return std::to_string(v); }

bool same(double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }
template <class T>
bool same(T a, T b) {
  return a == b;
}

std::string named(std::size_t index, const setpoint::Setpoint& s) {
  return "setpoint " + std::to_string(index) + " (trigger " + std::to_string(s.trigger_sequence) + ", track " +
         std::to_string(s.track_id) + ")";
}

}  // namespace

std::optional<std::string> first_setpoint_difference(std::span<const setpoint::Setpoint> live,
                                                     std::span<const setpoint::Setpoint> offline) {
  const std::size_t common = std::min(live.size(), offline.size());
  for (std::size_t i = 0; i < common; ++i) {
    const setpoint::Setpoint& a = live[i];
    const setpoint::Setpoint& b = offline[i];
    std::optional<std::string> diff;
    auto field = [&](const char* name, auto x, auto y) {
      if (!diff && !same(x, y)) diff = std::string(name) + ": live " + text(x) + ", offline " + text(y);
    };
    field("sequence", a.sequence, b.sequence);
    field("trigger_sequence", a.trigger_sequence, b.trigger_sequence);
    field("track_id", a.track_id, b.track_id);
    field("trigger_ns", a.trigger_ns, b.trigger_ns);
    field("t_impact_ns", a.t_impact_ns, b.t_impact_ns);
    field("x_m", a.x_m, b.x_m);
    field("y_m", a.y_m, b.y_m);
    field("cov_xx", a.cov_xx, b.cov_xx);
    field("cov_xy", a.cov_xy, b.cov_xy);
    field("cov_yy", a.cov_yy, b.cov_yy);
    if (diff) return named(i, a) + " differs: " + *diff;
  }
  if (live.size() == offline.size()) return std::nullopt;
  const bool live_longer = live.size() > offline.size();
  const setpoint::Setpoint& extra = live_longer ? live[common] : offline[common];
  return std::to_string(live.size()) + " live setpoints, " + std::to_string(offline.size()) + " offline; the first " +
         (live_longer ? "live one the offline replay lacks: " : "offline one the live run lacks: ") + named(common, extra);
}

}  // namespace dartcatch::tools
