#include "dartcatch/rt/runtime/hot_path.hpp"

#include <atomic>

namespace dartcatch::rt::hot_path {

namespace {
// constinit: usable from operator new before any dynamic initialisation has run.
constinit std::atomic<std::uint64_t> g_allocations{0};
constinit std::atomic<bool> g_enabled{false};
constinit thread_local bool t_hot = false;
}  // namespace

void mark_this_thread_hot() noexcept { t_hot = true; }
HotScope::HotScope() noexcept : was_hot_(t_hot) { t_hot = true; }
HotScope::~HotScope() { t_hot = was_hot_; }
std::uint64_t allocations() noexcept { return g_allocations.load(std::memory_order_relaxed); }
void note_allocation() noexcept {
  if (t_hot) g_allocations.fetch_add(1, std::memory_order_relaxed);
}
bool counting_enabled() noexcept { return g_enabled.load(std::memory_order_relaxed); }
void enable_counting() noexcept { g_enabled.store(true, std::memory_order_relaxed); }

}  // namespace dartcatch::rt::hot_path
