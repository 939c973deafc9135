#pragma once
// What every pool slot carries besides its pixels. Shared between processes, so it is plain
// data: trivially copyable, fixed layout, no pointers (the static_asserts are the contract).
#include <cstdint>
#include <type_traits>

#include "dartcatch/shm/telemetry_ring.hpp"

namespace dartcatch::shm {

struct Roi {
  std::uint16_t x = 0, y = 0, width = 0, height = 0;
};

enum class FrameStatus : std::uint8_t { ok, incomplete, corrupt };

struct FrameHeader {
  std::uint64_t trigger_sequence = 0;
  std::uint64_t trigger_ns = 0;
  std::uint64_t exposure_start_ns = 0;
  std::uint32_t exposure_us = 0;
  std::uint32_t payload_bytes = 0;  // bytes of the payload actually written
  std::uint16_t width = 0, height = 0;
  Roi roi;
  std::uint8_t camera = 0;
  FrameStatus status = FrameStatus::ok;
  std::uint8_t reserved[6] = {};
  std::uint64_t stage_ns[static_cast<int>(Stage::count)] = {};  // per-stage timestamps
};

// A payload type may live in shared memory only if it is plain bytes.
template <class T>
inline constexpr bool is_shm_payload_v = std::is_trivially_copyable_v<T> && std::is_standard_layout_v<T> &&
                                         !std::is_pointer_v<T> && !std::is_member_pointer_v<T>;

static_assert(is_shm_payload_v<FrameHeader>);
static_assert(sizeof(FrameHeader) == 104, "FrameHeader is part of the segment layout: bump layout_version");

}  // namespace dartcatch::shm
