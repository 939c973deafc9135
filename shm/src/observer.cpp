#include "dartcatch/shm/observer.hpp"

#include <cerrno>
#include <csignal>
#include <cstring>
#include <fcntl.h>
#include <new>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

namespace dartcatch::shm {
namespace {

std::unexpected<ObserveError> refuse(ObserveFailure kind, const std::string& name, const std::string& what) {
  return std::unexpected(ObserveError{kind, "shm segment '" + name + "': " + what});
}

}  // namespace

std::expected<Observer, ObserveError> Observer::observe(const std::string& name) {
  const int fd = shm_open(name.c_str(), O_RDONLY, 0);
  if (fd < 0) {
    const int e = errno;
    return refuse(e == ENOENT ? ObserveFailure::not_found : ObserveFailure::system, name,
                  std::string("shm_open failed: ") + std::strerror(e));
  }
  struct stat st {};
  if (fstat(fd, &st) != 0) {
    const int e = errno;
    close(fd);
    return refuse(ObserveFailure::system, name, std::string("fstat failed: ") + std::strerror(e));
  }
  const auto bytes = static_cast<std::size_t>(st.st_size);
  // The producer creates the name first and sizes it next: empty is "not yet", not "other".
  if (bytes == 0) {
    close(fd);
    return refuse(ObserveFailure::not_live, name, "not live yet (being created by its producer: not sized yet)");
  }
  if (bytes < sizeof(SegmentHeader)) {
    close(fd);
    return refuse(ObserveFailure::incompatible, name,
                  "only " + std::to_string(bytes) + " bytes, smaller than a segment header");
  }
  // The header first, alone: its magic and version say whether the rest may be read at all.
  void* head = mmap(nullptr, sizeof(SegmentHeader), PROT_READ, MAP_SHARED, fd, 0);
  if (head == MAP_FAILED) {
    const int e = errno;
    close(fd);
    return refuse(ObserveFailure::system, name, std::string("mmap failed: ") + std::strerror(e));
  }
  const auto* h = static_cast<const SegmentHeader*>(head);
  // A producer fills the header after sizing the segment and pre-faulting it, and marks it live
  // last: until then the fields may be zero or half written, which is "not yet", not "other".
  // The magic and layout version come first and stay where they are in every version.
  std::string refused;
  ObserveFailure kind = ObserveFailure::not_live;
  std::uint64_t wanted = 0;
  const std::uint64_t magic = h->magic;
  const std::uint32_t version = h->layout_version;
  if (magic == 0 || (magic == segment_magic && version == 0)) {
    refused = "not live yet (being created by its producer)";
  } else if (magic != segment_magic || version != layout_version) {
    kind = ObserveFailure::incompatible;
    refused = check_compatible(*h, bytes, nullptr).error().message;
  } else if (h->state.load(std::memory_order_acquire) != SegmentState::live) {
    refused = "not live (being created or retired by its producer)";
  } else if (auto ok = check_compatible(*h, bytes, nullptr); !ok) {
    kind = ObserveFailure::incompatible;
    refused = ok.error().message;
  } else {
    wanted = h->layout.payloads;
  }
  munmap(head, sizeof(SegmentHeader));
  if (!refused.empty()) {
    close(fd);
    return refuse(kind, name, refused);
  }
  // Everything up to the payloads: header, tables, latest state, telemetry, CAN TX. Pixels are not needed.
  void* p = mmap(nullptr, wanted, PROT_READ, MAP_SHARED, fd, 0);
  const int e = errno;
  close(fd);
  if (p == MAP_FAILED) return refuse(ObserveFailure::system, name, std::string("mmap failed: ") + std::strerror(e));
  Observer o;
  o.base_ = static_cast<const std::byte*>(p);
  o.size_ = wanted;
  o.name_ = name;
  return o;
}

Observer::Observer(Observer&& other) noexcept : base_(other.base_), size_(other.size_), name_(std::move(other.name_)) {
  other.base_ = nullptr;
}

Observer& Observer::operator=(Observer&& other) noexcept {
  if (this != &other) {
    this->~Observer();
    ::new (this) Observer(std::move(other));
  }
  return *this;
}

Observer::~Observer() {
  if (base_ != nullptr) munmap(const_cast<std::byte*>(base_), size_);
  base_ = nullptr;
}

bool Observer::producer_alive() const noexcept {
  if (header().state.load(std::memory_order_acquire) != SegmentState::live) return false;
  const std::int32_t pid = header().producer_pid;
  return pid > 0 && (kill(pid, 0) == 0 || errno == EPERM);
}

}  // namespace dartcatch::shm
