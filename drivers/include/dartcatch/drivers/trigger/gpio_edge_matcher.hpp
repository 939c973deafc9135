#pragma once
// Read-back of the GPIO trigger: pairs the pulses the thread made with the rising edges the
// kernel stamped on the input line wired to the output (docs/trigger.md, GPIO).
//
// Each pulse opens a window on the edge timestamps, [commanded, commanded + half a period),
// cut short where the next pulse is commanded; `commanded` is the host time just before the
// line was set high, and a wired edge cannot be stamped before it. The first edge inside a
// pulse's window is that pulse's trigger time. Then:
//  - a second edge in the same window, or an edge in no window (between pulses, before the
//    first, or in a window already closed), is spurious: counted, never given a sequence;
//  - a window that closes without an edge is a missing pulse: a gap in the sequence, counted.
// The kernel delivers a line's edges in time order, so an edge after a window closes it; a
// window also closes by time, half a period after its end (edges stamped in it but read later
// than that count as spurious). Decisions come out in sequence order.
//
// Hot path: fixed capacity, no allocation; results go to a Sink the caller implements.
#include <array>
#include <cstddef>
#include <cstdint>

namespace dartcatch::trigger {

class GpioEdgeMatcher {
 public:
  class Sink {
   public:
    virtual void matched(std::uint64_t sequence, std::int64_t edge_ns, std::int64_t commanded_ns) = 0;
    virtual void missing(std::uint64_t sequence) = 0;

   protected:
    ~Sink() = default;
  };

  explicit GpioEdgeMatcher(std::int64_t half_period_ns);

  // A pulse is being made now. Sequences must increase (gaps allowed: skipped slots).
  void pulse(std::uint64_t sequence, std::int64_t commanded_ns, Sink& sink);
  // A rising edge the kernel stamped at edge_ns (edges in the order the kernel gave them).
  void edge(std::int64_t edge_ns, Sink& sink);
  // Closes the windows that ended more than half a period before now_ns.
  void expire(std::int64_t now_ns, Sink& sink);
  // Closes every window (the run ends); forgets everything but the counter.
  void flush(Sink& sink);

  std::uint64_t spurious_edges() const { return spurious_; }
  std::size_t open_windows() const { return count_; }

 private:
  struct Window {
    std::uint64_t sequence;
    std::int64_t begin_ns;
    std::int64_t end_ns;
    bool has_edge;
  };
  static constexpr std::size_t kWindows = 8;  // more open ones than this: the oldest is closed

  Window& at(std::size_t i) { return windows_[(first_ + i) % kWindows]; }
  void close_oldest(Sink& sink);

  std::int64_t half_period_ns_;
  std::array<Window, kWindows> windows_{};
  std::size_t first_ = 0;
  std::size_t count_ = 0;
  std::uint64_t spurious_ = 0;
};

}  // namespace dartcatch::trigger
