#pragma once
// Counting heap allocations made on the hot path. A pipeline thread marks itself hot once it has
// finished its set-up; the process's operator new replacement — linked into the `dartcatch`
// executable (tools/src/allocation_probe.cpp) and into the pipeline tests — calls
// note_allocation(), which counts only on hot threads. Without a replacement linked,
// counting_enabled() is false and the count means nothing.
#include <cstdint>

namespace dartcatch::rt::hot_path {

// From now on, allocations on the calling thread are counted (its set-up is done).
void mark_this_thread_hot() noexcept;
// Code of ours that runs on a thread someone else owns (a camera driver's delivery thread) is
// counted while one of these lives on that thread.
class HotScope {
 public:
  HotScope() noexcept;
  ~HotScope();
  HotScope(const HotScope&) = delete;
  HotScope& operator=(const HotScope&) = delete;

 private:
  bool was_hot_;
};
// Allocations on hot threads since the process started.
std::uint64_t allocations() noexcept;
// Called by an operator new replacement on every allocation, from any thread.
void note_allocation() noexcept;
// An operator new replacement that calls note_allocation() announced itself.
bool counting_enabled() noexcept;
void enable_counting() noexcept;

}  // namespace dartcatch::rt::hot_path
