#include "dartcatch/drivers/trigger/gpio_edge_matcher.hpp"

#include <algorithm>

namespace dartcatch::trigger {

GpioEdgeMatcher::GpioEdgeMatcher(std::int64_t half_period_ns) : half_period_ns_(half_period_ns) {}

void GpioEdgeMatcher::close_oldest(Sink& sink) {
  const Window w = at(0);
  first_ = (first_ + 1) % kWindows;
  --count_;
  if (!w.has_edge) sink.missing(w.sequence);
}

void GpioEdgeMatcher::pulse(std::uint64_t sequence, std::int64_t commanded_ns, Sink& sink) {
  if (count_ > 0) {
    Window& previous = at(count_ - 1);
    previous.end_ns = std::min(previous.end_ns, commanded_ns);
  }
  if (count_ == kWindows) close_oldest(sink);
  at(count_) = Window{sequence, commanded_ns, commanded_ns + half_period_ns_, false};
  ++count_;
}

void GpioEdgeMatcher::edge(std::int64_t edge_ns, Sink& sink) {
  // Edges come in time order: windows that end at or before this one can get no more edges.
  while (count_ > 0 && at(0).end_ns <= edge_ns) close_oldest(sink);
  if (count_ == 0 || edge_ns < at(0).begin_ns || at(0).has_edge) {
    ++spurious_;
    return;
  }
  Window& w = at(0);
  w.has_edge = true;
  sink.matched(w.sequence, edge_ns, w.begin_ns);
}

void GpioEdgeMatcher::expire(std::int64_t now_ns, Sink& sink) {
  while (count_ > 0 && at(0).end_ns + half_period_ns_ <= now_ns) close_oldest(sink);
}

void GpioEdgeMatcher::flush(Sink& sink) {
  while (count_ > 0) close_oldest(sink);
  first_ = 0;
}

}  // namespace dartcatch::trigger
