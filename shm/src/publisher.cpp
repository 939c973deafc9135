#include "dartcatch/shm/publisher.hpp"

#include <cerrno>
#include <csignal>

namespace dartcatch::shm {
namespace {

bool process_is_gone(std::int32_t pid) {
  // A zombie still answers kill(pid, 0); it counts as alive until its parent reaps it.
  return pid <= 0 || (kill(pid, 0) != 0 && errno == ESRCH);
}

}  // namespace

Result<Publisher> Publisher::create(const std::string& name, const SegmentConfig& config,
                                    const RegionOptions& options) {
  auto region = Region::create(name, config, options);
  if (!region) return std::unexpected(region.error());
  return Publisher(std::make_unique<detail::ChannelView>(std::move(*region)));
}

Publisher::~Publisher() {
  if (view_) view_->header->state.store(SegmentState::retired, std::memory_order_release);
}

std::uint32_t Publisher::reclaim_readers() noexcept {
  detail::ChannelView& v = *view_;
  std::uint32_t reclaimed = 0;
  for (std::uint32_t r = 0; r < v.max_readers; ++r) {
    detail::ReaderEntry& e = v.readers[r];
    const detail::ReaderState state = e.state.load(std::memory_order_acquire);
    if (state == detail::ReaderState::free) continue;
    if (state == detail::ReaderState::active && !process_is_gone(e.pid.load(std::memory_order_relaxed))) continue;
    // The reader is gone or has left: stop delivering to it, then take back every reference it
    // still holds or has queued. This runs on the producer's thread, so no publish is in flight.
    const std::uint32_t bit = 1u << r;
    v.header->active_reader_mask.fetch_and(~bit, std::memory_order_acq_rel);
    std::uint64_t refs = 0;
    for (std::uint32_t s = 0; s < v.slot_count; ++s)
      if ((v.slots[s].holders.load(std::memory_order_acquire) & bit) != 0 && v.drop_holder(s, bit)) ++refs;
    v.ring(r).reset_consumer_to_producer();
    v.header->counters.reclaimed_slot_refs.fetch_add(refs, std::memory_order_relaxed);
    v.header->counters.readers_reclaimed.fetch_add(1, std::memory_order_relaxed);
    e.received.store(0, std::memory_order_relaxed);
    e.ring_full_drops.store(0, std::memory_order_relaxed);
    e.pid.store(0, std::memory_order_relaxed);
    e.state.store(detail::ReaderState::free, std::memory_order_release);
    ++reclaimed;
  }
  return reclaimed;
}

}  // namespace dartcatch::shm
