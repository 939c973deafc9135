#pragma once
// The simulated trigger line as a camera::TriggerTimeline, for camera drivers that need trigger
// times (the Aravis backend in the simulated GigE cell).
#include "dartcatch/drivers/camera/trigger_timeline.hpp"
#include "dartcatch/drivers/sim/trigger_clock.hpp"

namespace dartcatch::sim {

class ClockTimeline final : public camera::TriggerTimeline {
 public:
  explicit ClockTimeline(const TriggerClock& clock) : clock_(clock) {}
  std::int64_t trigger_ns(std::int64_t sequence) const override { return clock_.trigger_ns(sequence); }
  std::int64_t period_ns() const override { return clock_.period_ns(); }

 private:
  const TriggerClock& clock_;
};

}  // namespace dartcatch::sim
