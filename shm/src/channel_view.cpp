#include "dartcatch/shm/channel_view.hpp"

#include <utility>

namespace dartcatch::shm::detail {

ChannelView::ChannelView(Region r) noexcept
    : region(std::move(r)),
      header(&region.header()),
      readers(region.at<ReaderEntry>(region.layout().reader_table)),
      slots(region.at<SlotControl>(region.layout().slot_control)),
      frames(region.at<FrameHeader>(region.layout().frame_headers)),
      payloads(region.at<std::byte>(region.layout().payloads)),
      payload_stride(region.layout().payload_stride),
      slot_count(region.config().slot_count),
      max_frame_bytes(region.config().max_frame_bytes),
      max_readers(region.config().max_readers) {}

std::uint32_t ChannelView::count_free() const noexcept {
  std::uint32_t n = 0;
  auto index = static_cast<std::uint32_t>(header->free_list_head.load(std::memory_order_acquire));
  while (index != no_slot && n <= slot_count) {
    ++n;
    index = slots[index].next_free.load(std::memory_order_relaxed);
  }
  return n;
}

}  // namespace dartcatch::shm::detail
