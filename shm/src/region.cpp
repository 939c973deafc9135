#include "dartcatch/shm/region.hpp"

#include <cerrno>
#include <cstring>
#include <ctime>
#include <fcntl.h>
#include <new>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include "dartcatch/shm/channel_view.hpp"

namespace dartcatch::shm {
namespace {

std::string where(const std::string& name) { return "shm segment '" + name + "': "; }
std::string sys_error(const char* call) { return std::string(call) + " failed: " + std::strerror(errno); }

std::uint64_t fresh_creation_id() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  static std::atomic<std::uint64_t> counter{0};
  const auto ns = static_cast<std::uint64_t>(ts.tv_sec) * 1'000'000'000ull + static_cast<std::uint64_t>(ts.tv_nsec);
  return ns ^ (static_cast<std::uint64_t>(getpid()) << 40) ^ (counter.fetch_add(1) << 20);
}

// Marks a previous producer's segment of this name retired (its readers then re-attach) and
// unlinks the name. A foreign or damaged object of that name is only unlinked.
void retire_existing(const std::string& name) {
  const int fd = shm_open(name.c_str(), O_RDWR, 0);
  if (fd < 0) return;
  struct stat st {};
  if (fstat(fd, &st) == 0 && static_cast<std::size_t>(st.st_size) >= sizeof(SegmentHeader)) {
    void* p = mmap(nullptr, sizeof(SegmentHeader), PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0);
    if (p != MAP_FAILED) {
      auto* h = static_cast<SegmentHeader*>(p);
      if (h->magic == segment_magic) h->state.store(SegmentState::retired, std::memory_order_release);
      munmap(p, sizeof(SegmentHeader));
    }
  }
  close(fd);
  shm_unlink(name.c_str());
}

void prepare_memory(std::byte* base, std::size_t size, bool touch, const RegionOptions& options,
                    MemoryOutcome& out) {
  if (options.huge_pages) out.huge_pages_advised = madvise(base, size, MADV_HUGEPAGE) == 0;
  if (touch) {
    // Writing one byte per page now costs the page faults here, not on the first frame.
    const long page = sysconf(_SC_PAGESIZE);
    for (std::size_t off = 0; off < size; off += static_cast<std::size_t>(page))
      reinterpret_cast<volatile std::byte*>(base)[off] = std::byte{0};
  }
  out.prefaulted = true;
  if (options.lock_memory) {
    out.locked = mlock(base, size) == 0;
    out.lock_errno = out.locked ? 0 : errno;
  }
}

void initialise(std::byte* base, const SegmentConfig& config) {
  auto* h = ::new (base) SegmentHeader();
  write_identity(*h, config);
  const SegmentLayout& l = h->layout;
  auto* readers = reinterpret_cast<detail::ReaderEntry*>(base + l.reader_table);
  for (std::uint32_t r = 0; r < config.max_readers; ++r) {
    ::new (&readers[r]) detail::ReaderEntry();
    detail::SlotRing::construct_at(base + l.reader_rings + r * l.reader_ring_stride, config.reader_ring_capacity);
  }
  auto* slots = reinterpret_cast<detail::SlotControl*>(base + l.slot_control);
  auto* frames = reinterpret_cast<FrameHeader*>(base + l.frame_headers);
  // The free list starts as 0 -> 1 -> ... -> n-1, so the first loans come in slot order.
  for (std::uint32_t s = 0; s < config.slot_count; ++s) {
    ::new (&slots[s]) detail::SlotControl();
    slots[s].next_free.store(s + 1 < config.slot_count ? s + 1 : detail::no_slot, std::memory_order_relaxed);
    ::new (&frames[s]) FrameHeader();
  }
  h->free_list_head.store(0, std::memory_order_relaxed);
  ::new (base + l.latest_state) detail::LatestBlock();
  TelemetryRing::construct_at(base + l.telemetry, config.telemetry_capacity);
  CanTxRing::construct_at(base + l.can_tx, config.telemetry_capacity);
  h->creation_id = fresh_creation_id();
  h->producer_pid = getpid();
  h->state.store(SegmentState::live, std::memory_order_release);
}

}  // namespace

std::string MemoryOutcome::describe() const {
  std::string s = prefaulted ? "pre-faulted" : "not pre-faulted";
  s += locked ? ", locked" : ", not locked (mlock: " + std::string(std::strerror(lock_errno)) + ")";
  s += huge_pages_advised ? ", huge pages advised" : ", no huge pages";
  return s;
}

Result<Region> Region::create(const std::string& name, const SegmentConfig& config, const RegionOptions& options) {
  if (auto ok = validate(config); !ok) return fail(where(name) + ok.error().message);
  retire_existing(name);
  const int fd = shm_open(name.c_str(), O_CREAT | O_EXCL | O_RDWR, static_cast<mode_t>(options.mode));
  if (fd < 0) return fail(where(name) + sys_error("shm_open"));
  const SegmentLayout layout = compute_layout(config);
  // fchmod because shm_open's mode is filtered by the umask.
  if (fchmod(fd, static_cast<mode_t>(options.mode)) != 0 ||
      ftruncate(fd, static_cast<off_t>(layout.total_bytes)) != 0) {
    const std::string message = where(name) + sys_error("fchmod/ftruncate");
    close(fd);
    shm_unlink(name.c_str());
    return fail(message);
  }
  void* p = mmap(nullptr, layout.total_bytes, PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0);
  close(fd);
  if (p == MAP_FAILED) {
    shm_unlink(name.c_str());
    return fail(where(name) + sys_error("mmap"));
  }
  Region region;
  region.base_ = static_cast<std::byte*>(p);
  region.size_ = layout.total_bytes;
  region.name_ = name;
  region.creator_ = true;
  prepare_memory(region.base_, region.size_, true, options, region.memory_);
  initialise(region.base_, config);
  return region;
}

Result<Region> Region::attach(const std::string& name, const SegmentConfig* expected, const RegionOptions& options) {
  const int fd = shm_open(name.c_str(), O_RDWR, 0);
  if (fd < 0) return fail(where(name) + sys_error("shm_open"));
  struct stat st {};
  if (fstat(fd, &st) != 0) {
    close(fd);
    return fail(where(name) + sys_error("fstat"));
  }
  const auto bytes = static_cast<std::size_t>(st.st_size);
  if (bytes < sizeof(SegmentHeader)) {
    close(fd);
    return fail(where(name) + "only " + std::to_string(bytes) + " bytes, smaller than a segment header");
  }
  void* p = mmap(nullptr, bytes, PROT_READ | PROT_WRITE, MAP_SHARED | MAP_POPULATE, fd, 0);
  close(fd);
  if (p == MAP_FAILED) return fail(where(name) + sys_error("mmap"));
  Region region;
  region.base_ = static_cast<std::byte*>(p);
  region.size_ = bytes;
  region.name_ = name;
  if (auto ok = check_compatible(region.header(), bytes, expected); !ok) return fail(where(name) + ok.error().message);
  if (region.header().state.load(std::memory_order_acquire) != SegmentState::live)
    return fail(where(name) + "not live (being created or retired by its producer)");
  prepare_memory(region.base_, region.size_, false, options, region.memory_);
  return region;
}

Region::Region(Region&& o) noexcept
    : base_(o.base_), size_(o.size_), name_(std::move(o.name_)), creator_(o.creator_), memory_(o.memory_) {
  o.base_ = nullptr;
  o.creator_ = false;
}

Region& Region::operator=(Region&& o) noexcept {
  if (this != &o) {
    this->~Region();
    ::new (this) Region(std::move(o));
  }
  return *this;
}

Region::~Region() {
  if (base_ == nullptr) return;
  const std::uint64_t mine = header().creation_id;
  munmap(base_, size_);
  base_ = nullptr;
  if (!creator_) return;
  // Unlink only if the name still refers to this segment, not to a successor's.
  const int fd = shm_open(name_.c_str(), O_RDONLY, 0);
  if (fd < 0) return;
  void* p = mmap(nullptr, sizeof(SegmentHeader), PROT_READ, MAP_SHARED, fd, 0);
  close(fd);
  if (p == MAP_FAILED) return;
  const bool same = static_cast<const SegmentHeader*>(p)->creation_id == mine;
  munmap(p, sizeof(SegmentHeader));
  if (same) shm_unlink(name_.c_str());
}

}  // namespace dartcatch::shm
