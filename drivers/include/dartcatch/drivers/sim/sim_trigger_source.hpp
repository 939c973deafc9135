#pragma once
// The simulated cell's trigger line as a trigger source: its events are the TriggerClock's
// pulses (the same ones the simulated cameras expose on), handed out once their time has come.
// No thread: poll_event() compares the next pulse's time with the clock. Either it follows a
// cell's clock (the live run: events and frames agree exactly), or start() makes its own at
// the settings' rate (the `dartcatch trigger` command).
#include <atomic>
#include <cstdint>
#include <optional>
#include <string>

#include "dartcatch/drivers/sim/scene.hpp"
#include "dartcatch/drivers/sim/trigger_clock.hpp"
#include "dartcatch/drivers/trigger/trigger_source.hpp"

namespace dartcatch::sim {

class SimTriggerSource final : public trigger::TriggerSource {
 public:
  // Follows `clock` (which must outlive the source); start()'s rate must match it.
  explicit SimTriggerSource(const TriggerClock& clock);
  // Makes its own clock at start(), at the settings' rate, jitter from `scene`.
  explicit SimTriggerSource(SceneConfig scene);

  const std::string& name() const override { return name_; }
  trigger::TriggerSourceKind kind() const override { return trigger::TriggerSourceKind::simulated; }
  Result<void> start(const trigger::TriggerSettings& settings) override;
  void stop() override;
  bool poll_event(trigger::TriggerEvent& out) override;
  trigger::TriggerStatus status() const override;

 private:
  const TriggerClock* clock_ = nullptr;
  std::optional<TriggerClock> own_clock_;
  SceneConfig scene_;
  std::string name_;
  std::uint64_t count_ = 0;
  std::int64_t next_sequence_ = 0;
  std::atomic<bool> running_{false};
  std::atomic<std::uint64_t> events_{0};
};

}  // namespace dartcatch::sim
