#pragma once
// A recorded trigger log played back with its exact timing: jitter, gaps and bursts as they
// were. ReplayTimeline says when each pulse happens in this run (the log's times shifted so its
// first event is at `first_host_ns`): the simulated cameras expose on it. ReplayTriggerSource
// hands out the log's events at those times, as the recorded source did: an event missing from
// the log (a gap in its sequence: the pulse happened, its event was lost) is a pulse the cameras
// expose on and no event reports; a pulse that was never made is simply not in the log (a
// longer interval). Sequences are the log's, counted from its first event.
#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

#include "dartcatch/drivers/camera/trigger_timeline.hpp"
#include "dartcatch/drivers/trigger/trigger_source.hpp"

namespace dartcatch::trigger {

class ReplayTimeline final : public camera::TriggerTimeline {
 public:
  // `events` as read_trigger_log returns them (at least one; sequences and times increasing).
  ReplayTimeline(std::vector<TriggerEvent> events, std::int64_t first_host_ns);

  // A pulse missing from the log is placed between its neighbours, in proportion to sequence;
  // after the last event the nominal period continues.
  std::int64_t trigger_ns(std::int64_t sequence) const override;
  std::int64_t period_ns() const override { return period_ns_; }  // the log's median interval per sequence step

  std::int64_t last_sequence() const { return last_sequence_; }
  std::size_t event_count() const { return events_.size(); }
  const TriggerEvent& event(std::size_t index) const { return events_[index]; }  // sequence/host_ns replayed
  std::int64_t first_host_ns() const { return first_host_ns_; }

 private:
  std::vector<TriggerEvent> events_;  // sequence from 0, host_ns shifted to this run
  std::int64_t first_host_ns_, period_ns_, last_sequence_;
};

class ReplayTriggerSource final : public TriggerSource {
 public:
  // Plays `timeline` (which must outlive the source).
  explicit ReplayTriggerSource(const ReplayTimeline& timeline, std::string log_name);

  const std::string& name() const override { return name_; }
  TriggerSourceKind kind() const override { return TriggerSourceKind::replay; }
  // The settings are validated (output 0 only); the times are the log's, not the rate's.
  Result<void> start(const TriggerSettings& settings) override;
  void stop() override;
  bool poll_event(TriggerEvent& out) override;  // hot path: no allocation, no lock
  TriggerStatus status() const override;

 private:
  const ReplayTimeline& timeline_;
  std::string name_;
  std::uint64_t count_ = 0;
  std::size_t next_ = 0;
  std::atomic<bool> running_{false};
  std::atomic<std::uint64_t> events_{0}, gaps_{0};
};

}  // namespace dartcatch::trigger
