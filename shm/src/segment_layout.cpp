#include "dartcatch/shm/segment_layout.hpp"

#include <string>

#include "dartcatch/shm/channel_view.hpp"

namespace dartcatch::shm {
namespace {

constexpr std::uint64_t page_bytes = 4096;

constexpr std::uint64_t round_up(std::uint64_t n, std::uint64_t to) { return (n + to - 1) / to * to; }

void compare(std::string& diffs, const char* field, std::uint64_t found, std::uint64_t expected) {
  if (found == expected) return;
  if (!diffs.empty()) diffs += "; ";
  diffs += std::string(field) + ": segment has " + std::to_string(found) + ", this process expects " +
           std::to_string(expected);
}

}  // namespace

Result<void> validate(const SegmentConfig& c) {
  if (c.slot_count == 0 || c.slot_count >= detail::no_slot) return fail("shm config: slot_count must be >= 1");
  if (c.max_frame_bytes == 0) return fail("shm config: max_frame_bytes must be >= 1");
  if (c.max_readers == 0 || c.max_readers > max_readers_limit)
    return fail("shm config: max_readers must be 1.." + std::to_string(max_readers_limit) + ", got " +
                std::to_string(c.max_readers));
  if (!detail::SlotRing::valid_capacity(c.reader_ring_capacity))
    return fail("shm config: reader_ring_capacity must be a power of two, got " +
                std::to_string(c.reader_ring_capacity));
  if (c.telemetry_capacity == 0) return fail("shm config: telemetry_capacity must be >= 1");
  return {};
}

SegmentLayout compute_layout(const SegmentConfig& c) {
  SegmentLayout l;
  l.reader_table = round_up(sizeof(SegmentHeader), cache_line);
  l.reader_rings = round_up(l.reader_table + c.max_readers * sizeof(detail::ReaderEntry), cache_line);
  l.reader_ring_stride = round_up(detail::SlotRing::bytes_for(c.reader_ring_capacity), cache_line);
  l.slot_control = l.reader_rings + c.max_readers * l.reader_ring_stride;
  l.frame_headers = round_up(l.slot_control + c.slot_count * sizeof(detail::SlotControl), cache_line);
  l.latest_state = round_up(l.frame_headers + c.slot_count * sizeof(FrameHeader), cache_line);
  l.telemetry = round_up(l.latest_state + sizeof(detail::LatestBlock), cache_line);
  l.can_tx = round_up(l.telemetry + TelemetryRing::bytes_for(c.telemetry_capacity), cache_line);
  l.payloads = round_up(l.can_tx + CanTxRing::bytes_for(c.telemetry_capacity), page_bytes);
  l.payload_stride = round_up(c.max_frame_bytes, page_bytes);
  l.total_bytes = l.payloads + c.slot_count * l.payload_stride;
  return l;
}

void write_identity(SegmentHeader& h, const SegmentConfig& config) {
  h.magic = segment_magic;
  h.layout_version = layout_version;
  h.header_bytes = sizeof(SegmentHeader);
  h.frame_header_bytes = sizeof(FrameHeader);
  h.latest_state_bytes = sizeof(LatestState);
  h.telemetry_entry_bytes = sizeof(StageTimestamps);
  h.can_tx_entry_bytes = sizeof(CanTxStamp);
  h.config = config;
  h.layout = compute_layout(config);
}

Result<void> check_compatible(const SegmentHeader& found, std::uint64_t segment_bytes,
                              const SegmentConfig* expected) {
  if (found.magic != segment_magic) return fail("not a dartcatch frame segment (magic differs)");
  std::string diffs;
  compare(diffs, "layout_version", found.layout_version, layout_version);
  compare(diffs, "header_bytes", found.header_bytes, sizeof(SegmentHeader));
  compare(diffs, "frame_header_bytes", found.frame_header_bytes, sizeof(FrameHeader));
  compare(diffs, "latest_state_bytes", found.latest_state_bytes, sizeof(LatestState));
  compare(diffs, "telemetry_entry_bytes", found.telemetry_entry_bytes, sizeof(StageTimestamps));
  compare(diffs, "can_tx_entry_bytes", found.can_tx_entry_bytes, sizeof(CanTxStamp));
  if (!diffs.empty()) return fail("incompatible segment layout: " + diffs);
  if (expected != nullptr) {
    compare(diffs, "slot_count", found.config.slot_count, expected->slot_count);
    compare(diffs, "max_frame_bytes", found.config.max_frame_bytes, expected->max_frame_bytes);
    compare(diffs, "max_readers", found.config.max_readers, expected->max_readers);
    compare(diffs, "reader_ring_capacity", found.config.reader_ring_capacity, expected->reader_ring_capacity);
    compare(diffs, "telemetry_capacity", found.config.telemetry_capacity, expected->telemetry_capacity);
    if (!diffs.empty()) return fail("segment configuration differs: " + diffs);
  }
  if (auto ok = validate(found.config); !ok) return fail("segment holds an invalid configuration: " + ok.error().message);
  if (!(found.layout == compute_layout(found.config))) return fail("segment offsets differ from this build's layout");
  compare(diffs, "segment bytes", segment_bytes, found.layout.total_bytes);
  if (segment_bytes < found.layout.total_bytes) return fail("segment too small: " + diffs);
  return {};
}

}  // namespace dartcatch::shm
