#include "dartcatch/drivers/sim/sim_trigger_source.hpp"
#include "dartcatch/drivers/monotonic_time.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <ctime>
#include <utility>

namespace dartcatch::sim {
namespace {

std::int64_t now_ns() noexcept { return dartcatch::detail::monotonic_now_ns(); }

}  // namespace

SimTriggerSource::SimTriggerSource(const TriggerClock& clock) : clock_(&clock), name_("sim (the cell's trigger clock)") {}

SimTriggerSource::SimTriggerSource(SceneConfig scene) : scene_(std::move(scene)), name_("sim") {}

Result<void> SimTriggerSource::start(const trigger::TriggerSettings& settings) {
  if (auto ok = trigger::validate(settings); !ok) return ok;
  for (std::size_t i = 1; i < settings.outputs.size(); ++i) {
    if (settings.outputs[i].enabled) return fail("trigger sim: output " + std::to_string(i) + " does not exist (the simulated line is output 0)");
  }
  if (running_.load()) return fail("trigger sim: already started");
  const std::int64_t period = std::llround(1e9 / settings.rate_hz);
  if (clock_ != nullptr) {
    // The cameras expose on the cell's clock; a different rate would make events no frame has.
    if (std::llabs(clock_->period_ns() - period) > 1)
      return fail("trigger sim: rate " + std::to_string(settings.rate_hz) + " Hz differs from the cell's trigger clock (" +
                  std::to_string(1e9 / static_cast<double>(clock_->period_ns())) + " Hz)");
    // Pulses already past are not events of this start: begin with the next one.
    const std::int64_t now = now_ns();
    std::int64_t next = std::max<std::int64_t>((now - clock_->trigger_ns(0)) / clock_->period_ns(), 0);
    while (next > 0 && clock_->trigger_ns(next - 1) > now) --next;
    while (clock_->trigger_ns(next) <= now) ++next;
    next_sequence_ = next;
  } else {
    SceneConfig scene = scene_;
    scene.fps = settings.rate_hz;
    own_clock_.emplace(scene, now_ns() + period);
    next_sequence_ = 0;
    name_ = "sim " + std::to_string(static_cast<long long>(std::llround(settings.rate_hz))) + " Hz";
  }
  count_ = settings.count;
  running_.store(true);
  return {};
}

void SimTriggerSource::stop() { running_.store(false); }

bool SimTriggerSource::poll_event(trigger::TriggerEvent& out) {
  if (!running_.load(std::memory_order_relaxed)) return false;
  if (count_ != 0 && events_.load(std::memory_order_relaxed) >= count_) {
    running_.store(false);
    return false;
  }
  const TriggerClock& clock = clock_ != nullptr ? *clock_ : *own_clock_;
  const std::int64_t t = clock.trigger_ns(next_sequence_);
  if (t > now_ns()) return false;
  out = trigger::TriggerEvent{};
  out.sequence = next_sequence_++;
  out.host_ns = t;
  out.source = trigger::TriggerSourceKind::simulated;
  out.quality = trigger::TimestampQuality::scheduled;
  events_.fetch_add(1, std::memory_order_relaxed);
  return true;
}

trigger::TriggerStatus SimTriggerSource::status() const {
  trigger::TriggerStatus s;
  s.state = running_.load(std::memory_order_relaxed) ? trigger::TriggerState::running : trigger::TriggerState::stopped;
  s.counters.events = events_.load(std::memory_order_relaxed);
  return s;
}

}  // namespace dartcatch::sim
