#include "dartcatch/drivers/trigger/replay_trigger_source.hpp"
#include "dartcatch/drivers/monotonic_time.hpp"

#include <algorithm>
#include <ctime>

namespace dartcatch::trigger {

namespace {

std::int64_t now_ns() noexcept { return dartcatch::detail::monotonic_now_ns(); }

}  // namespace

ReplayTimeline::ReplayTimeline(std::vector<TriggerEvent> events, std::int64_t first_host_ns)
    : events_(std::move(events)), first_host_ns_(first_host_ns), period_ns_(1), last_sequence_(0) {
  if (events_.empty()) return;
  const std::int64_t seq0 = events_.front().sequence, host0 = events_.front().host_ns;
  std::vector<std::int64_t> per_step;
  for (std::size_t i = 0; i < events_.size(); ++i) {
    TriggerEvent& e = events_[i];
    e.sequence -= seq0;
    e.host_ns = e.host_ns - host0 + first_host_ns;
    if (i > 0) per_step.push_back((e.host_ns - events_[i - 1].host_ns) / (e.sequence - events_[i - 1].sequence));
  }
  if (!per_step.empty()) {
    std::nth_element(per_step.begin(), per_step.begin() + static_cast<std::ptrdiff_t>(per_step.size() / 2), per_step.end());
    period_ns_ = std::max<std::int64_t>(per_step[per_step.size() / 2], 1);
  } else {
    period_ns_ = 10'000'000;
  }
  last_sequence_ = events_.back().sequence;
}

std::int64_t ReplayTimeline::trigger_ns(std::int64_t sequence) const {
  if (events_.empty()) return first_host_ns_ + sequence * period_ns_;
  if (sequence >= last_sequence_) return events_.back().host_ns + (sequence - last_sequence_) * period_ns_;
  if (sequence <= 0) return events_.front().host_ns + sequence * period_ns_;
  const auto after = std::lower_bound(events_.begin(), events_.end(), sequence,
                                      [](const TriggerEvent& e, std::int64_t s) { return e.sequence < s; });
  if (after->sequence == sequence) return after->host_ns;
  const auto before = after - 1;  // a pulse the log has no event for: between its neighbours
  return before->host_ns + (after->host_ns - before->host_ns) * (sequence - before->sequence) / (after->sequence - before->sequence);
}

ReplayTriggerSource::ReplayTriggerSource(const ReplayTimeline& timeline, std::string log_name)
    : timeline_(timeline), name_("replay " + std::move(log_name)) {}

Result<void> ReplayTriggerSource::start(const TriggerSettings& settings) {
  if (auto ok = validate(settings); !ok) return ok;
  for (std::size_t i = 1; i < settings.outputs.size(); ++i) {
    if (settings.outputs[i].enabled) return fail("trigger replay: output " + std::to_string(i) + " does not exist (a log has output 0)");
  }
  if (running_.load()) return fail("trigger replay: already started");
  if (timeline_.event_count() == 0) return fail("trigger replay: the log has no events");
  // Events already past are not events of this start: begin with the next one.
  const std::int64_t now = now_ns();
  next_ = 0;
  while (next_ < timeline_.event_count() && timeline_.event(next_).host_ns <= now) ++next_;
  count_ = settings.count;
  running_.store(true);
  return {};
}

void ReplayTriggerSource::stop() { running_.store(false); }

bool ReplayTriggerSource::poll_event(TriggerEvent& out) {
  if (!running_.load(std::memory_order_relaxed)) return false;
  if (next_ >= timeline_.event_count() || (count_ != 0 && events_.load(std::memory_order_relaxed) >= count_)) {
    running_.store(false);
    return false;
  }
  const TriggerEvent& e = timeline_.event(next_);
  if (e.host_ns > now_ns()) return false;
  // Pulses whose events the log lacks: what the recorded source reported lost.
  if (next_ > 0 && e.sequence > timeline_.event(next_ - 1).sequence + 1)
    gaps_.fetch_add(static_cast<std::uint64_t>(e.sequence - timeline_.event(next_ - 1).sequence - 1), std::memory_order_relaxed);
  out = e;
  out.source = TriggerSourceKind::replay;
  ++next_;
  events_.fetch_add(1, std::memory_order_relaxed);
  return true;
}

TriggerStatus ReplayTriggerSource::status() const {
  TriggerStatus s;
  s.state = running_.load(std::memory_order_relaxed) ? TriggerState::running : TriggerState::stopped;
  s.counters.events = events_.load(std::memory_order_relaxed);
  s.counters.sequence_gaps = gaps_.load(std::memory_order_relaxed);
  return s;
}

}  // namespace dartcatch::trigger
