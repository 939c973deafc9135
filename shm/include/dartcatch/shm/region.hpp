#pragma once
// One named shared-memory segment (POSIX shm_open, mode 0660), mapped, pre-faulted and locked
// where the system allows it. Creation and attach are off the hot path and return Result with a
// message; everything in the segment is addressed by offset from base().
#include <cstddef>
#include <cstdint>
#include <string>

#include "dartcatch/drivers/error.hpp"
#include "dartcatch/shm/segment_layout.hpp"

namespace dartcatch::shm {

// Best-effort memory preparation; reported, never fatal (mlock needs RLIMIT_MEMLOCK or
// CAP_IPC_LOCK, which a dev machine often lacks).
struct MemoryOutcome {
  bool prefaulted = false;       // every page touched at create / MAP_POPULATE at attach
  bool locked = false;           // mlock succeeded
  int lock_errno = 0;            // why not, when not
  bool huge_pages_advised = false;  // madvise(MADV_HUGEPAGE) accepted
  std::string describe() const;
};

struct RegionOptions {
  unsigned mode = 0660;
  bool lock_memory = true;
  bool huge_pages = true;
};

class Region {
 public:
  // Creates the segment `name` ("/dartcatch-cam0"). An existing segment of that name (a
  // previous producer) is marked retired, so its readers re-attach, and replaced.
  static Result<Region> create(const std::string& name, const SegmentConfig& config,
                               const RegionOptions& options = {});
  // Attaches to an existing live segment. With `expected` set, its configuration must match too.
  static Result<Region> attach(const std::string& name, const SegmentConfig* expected = nullptr,
                               const RegionOptions& options = {});

  Region(Region&& other) noexcept;
  Region& operator=(Region&& other) noexcept;
  Region(const Region&) = delete;
  Region& operator=(const Region&) = delete;
  ~Region();  // unmaps; the creator also unlinks the name (mapped readers keep their view)

  std::byte* base() const noexcept { return base_; }
  std::size_t size() const noexcept { return size_; }
  SegmentHeader& header() const noexcept { return *reinterpret_cast<SegmentHeader*>(base_); }
  const SegmentLayout& layout() const noexcept { return header().layout; }
  const SegmentConfig& config() const noexcept { return header().config; }
  bool is_creator() const noexcept { return creator_; }
  const std::string& name() const noexcept { return name_; }
  const MemoryOutcome& memory() const noexcept { return memory_; }

  template <class T>
  T* at(std::uint64_t offset) const noexcept { return reinterpret_cast<T*>(base_ + offset); }
  std::uint64_t offset_of(const void* p) const noexcept {
    return static_cast<std::uint64_t>(static_cast<const std::byte*>(p) - base_);
  }

 private:
  Region() = default;
  std::byte* base_ = nullptr;
  std::size_t size_ = 0;
  std::string name_;
  bool creator_ = false;
  MemoryOutcome memory_;
};

}  // namespace dartcatch::shm
