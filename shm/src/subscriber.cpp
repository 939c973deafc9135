#include "dartcatch/shm/subscriber.hpp"

namespace dartcatch::shm {

Result<Subscriber> Subscriber::attach(const std::string& name, const SegmentConfig* expected,
                                      const RegionOptions& options) {
  auto region = Region::attach(name, expected, options);
  if (!region) return std::unexpected(region.error());
  auto view = std::make_unique<detail::ChannelView>(std::move(*region));
  const auto pid = static_cast<std::int32_t>(getpid());
  for (std::uint32_t r = 0; r < view->max_readers; ++r) {
    detail::ReaderEntry& e = view->readers[r];
    auto expected_state = detail::ReaderState::free;
    if (!e.state.compare_exchange_strong(expected_state, detail::ReaderState::active, std::memory_order_acq_rel))
      continue;
    e.pid.store(pid, std::memory_order_relaxed);
    view->header->active_reader_mask.fetch_or(1u << r, std::memory_order_acq_rel);
    return Subscriber(std::move(view), r, pid);
  }
  return fail("shm segment '" + name + "': all " + std::to_string(view->max_readers) + " reader ids are taken");
}

Subscriber::~Subscriber() {
  if (!view_) return;
  detail::ChannelView& v = *view_;
  detail::ReaderEntry& me = v.readers[reader_];
  if (me.state.load(std::memory_order_acquire) != detail::ReaderState::active || me.pid.load() != pid_) return;
  const std::uint32_t bit = 1u << reader_;
  v.header->active_reader_mask.fetch_and(~bit, std::memory_order_acq_rel);
  // Release what is queued now; whatever the producer pushed after that is reclaimed by it.
  std::uint32_t slot = 0;
  while (v.ring(reader_).try_pop(slot)) v.drop_holder(slot, bit);
  me.state.store(detail::ReaderState::leaving, std::memory_order_release);
}

}  // namespace dartcatch::shm
