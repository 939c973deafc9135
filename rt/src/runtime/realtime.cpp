#include "dartcatch/rt/runtime/realtime.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/resource.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstdlib>
#include <cstring>

namespace dartcatch::rt {

namespace {

constexpr std::size_t kMaxThreadName = 15;  // the kernel's limit (16 bytes with the NUL)
constexpr int kMaxFifoPriority = 99;

std::string errno_text(int error) {
  std::string text = std::strerror(error);
  text += " (errno ";
  text += std::to_string(error);
  text += ')';
  return text;
}

void warn(SetupOutcome& outcome, std::string message) {
  outcome.ok = false;
  outcome.warnings.push_back(std::move(message));
}

[[maybe_unused]] std::string memlock_limit_text() {
  rlimit limit{};
  if (getrlimit(RLIMIT_MEMLOCK, &limit) != 0) return "unknown";
  if (limit.rlim_cur == RLIM_INFINITY) return "unlimited";
  return std::to_string(limit.rlim_cur / 1024) + " KiB";
}

// Touches `bytes` of this thread's stack below the caller's frame, so those pages are mapped
// (and, after mlockall, locked) before the hot path needs them. noinline keeps the array in a
// frame of its own; volatile keeps the compiler from dropping the writes.
constexpr std::size_t kStackChunk = 16 * 1024;

[[gnu::noinline]] void touch_stack_chunk(std::size_t remaining) {
  volatile unsigned char chunk[kStackChunk];
  for (std::size_t i = 0; i < kStackChunk; i += 256) chunk[i] = 0;
  // Recursion in fixed chunks rather than one large VLA/alloca: -Wpedantic refuses VLAs and the
  // chunk size bounds each frame.
  if (remaining > kStackChunk) touch_stack_chunk(remaining - kStackChunk);
  chunk[0] = chunk[0];
}

// How much of this thread's stack lies below the current frame, less a safety margin for the
// touching frames themselves and whatever runs after; 0 when it cannot be told.
std::size_t stack_room() {
  constexpr std::size_t kMargin = 64 * 1024;
  pthread_attr_t attr;
  if (pthread_getattr_np(pthread_self(), &attr) != 0) return 0;
  void* lowest = nullptr;
  std::size_t size = 0;
  const int error = pthread_attr_getstack(&attr, &lowest, &size);
  pthread_attr_destroy(&attr);
  if (error != 0 || lowest == nullptr) return 0;
  unsigned char here = 0;
  const auto top = reinterpret_cast<std::uintptr_t>(&here);
  const auto bottom = reinterpret_cast<std::uintptr_t>(lowest);
  if (top <= bottom + kMargin) return 0;
  return top - bottom - kMargin;
}

// The CPUs this thread may currently run on (the process's allowed set, after taskset/cgroups).
bool allowed_cpus(cpu_set_t& set) {
  CPU_ZERO(&set);
  return sched_getaffinity(0, sizeof set, &set) == 0;
}

void apply_name(const ThreadPlacement& placement, SetupOutcome& outcome) {
  if (placement.name.empty()) return;
  const std::string name = placement.name.substr(0, kMaxThreadName);
  const int error = pthread_setname_np(pthread_self(), name.c_str());
  if (error != 0) warn(outcome, "thread name '" + name + "' not set: " + errno_text(error));
}

void apply_affinity(const ThreadPlacement& placement, SetupOutcome& outcome) {
  if (placement.cpus.empty()) return;
  cpu_set_t allowed;
  if (!allowed_cpus(allowed)) {
    warn(outcome, "CPU affinity not set: cannot read the allowed CPUs: " + errno_text(errno));
    return;
  }
  const int configured = available_cpus();
  cpu_set_t wanted;
  CPU_ZERO(&wanted);
  int accepted = 0;
  for (const int cpu : placement.cpus) {
    if (cpu < 0 || cpu >= CPU_SETSIZE || !CPU_ISSET(static_cast<std::size_t>(cpu), &allowed)) {
      warn(outcome, "thread '" + placement.name + "': CPU " + std::to_string(cpu) +
                        " is not available to this process (" + std::to_string(configured) +
                        " CPUs allowed); skipped");
      continue;
    }
    CPU_SET(static_cast<std::size_t>(cpu), &wanted);
    ++accepted;
  }
  if (accepted == 0) {
    warn(outcome, "thread '" + placement.name +
                      "': none of the configured CPUs is available; keeping the current affinity");
    return;
  }
  const int error = pthread_setaffinity_np(pthread_self(), sizeof wanted, &wanted);
  if (error != 0) {
    warn(outcome, "thread '" + placement.name + "': CPU affinity not set: " + errno_text(error));
  }
}

void apply_scheduler(const ThreadPlacement& placement, SetupOutcome& outcome) {
  int priority = placement.priority;
  if (priority < 0 || priority > kMaxFifoPriority) {
    const int clamped = std::clamp(priority, 0, kMaxFifoPriority);
    warn(outcome, "thread '" + placement.name + "': priority " + std::to_string(priority) +
                      " is outside 0..99; using " + std::to_string(clamped));
    priority = clamped;
  }
  sched_param param{};
  int policy = SCHED_OTHER;
  if (priority > 0) {
    policy = SCHED_FIFO;
    param.sched_priority = std::min(priority, sched_get_priority_max(SCHED_FIFO));
  }
  const int error = pthread_setschedparam(pthread_self(), policy, &param);
  if (error == 0) return;
  if (policy == SCHED_FIFO) {
    if (error == EPERM) {
      warn(outcome, "thread '" + placement.name + "': SCHED_FIFO priority " + std::to_string(priority) +
                        " not permitted (needs CAP_SYS_NICE or RLIMIT_RTPRIO); running at normal priority");
    } else {
      warn(outcome, "thread '" + placement.name + "': SCHED_FIFO priority " + std::to_string(priority) +
                        " not set: " + errno_text(error) + "; running at normal priority");
    }
    return;
  }
  warn(outcome, "thread '" + placement.name + "': normal scheduler not set: " + errno_text(error));
}

}  // namespace

SetupOutcome lock_and_prefault_memory(std::size_t stack_bytes, std::size_t heap_bytes) {
  SetupOutcome outcome;
#if defined(__SANITIZE_THREAD__) || defined(__SANITIZE_ADDRESS__)
  // A sanitizer maps terabytes of shadow memory: locking all of it would exhaust the machine.
  warn(outcome, "memory not locked: built with a sanitizer");
#else
  if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
    const int error = errno;
    std::string message = "memory not locked: mlockall failed: " + errno_text(error);
    if (error == ENOMEM || error == EPERM) {
      message += "; RLIMIT_MEMLOCK is " + memlock_limit_text() +
                 " (raise it with ulimit -l / limits.conf, or grant CAP_IPC_LOCK); page faults may stall the hot path";
    }
    warn(outcome, std::move(message));
  }
#endif
  if (stack_bytes > 0) {
    const std::size_t room = stack_room();
    if (stack_bytes > room) {
      warn(outcome, "stack pre-fault limited to " + std::to_string(room / 1024) + " KiB of the " +
                        std::to_string(stack_bytes / 1024) + " KiB asked for: the thread's stack is smaller");
      stack_bytes = room;
    }
    if (stack_bytes > 0) touch_stack_chunk(stack_bytes);
  }
  if (heap_bytes > 0) {
    void* block = std::malloc(heap_bytes);
    if (block == nullptr) {
      warn(outcome, "heap not pre-faulted: cannot allocate " + std::to_string(heap_bytes) + " bytes");
    } else {
      // Written, not just allocated: the kernel maps pages on first touch. Freed memory stays
      // in the allocator (and, with MCL_FUTURE, locked) for later allocations at start-up.
      std::memset(block, 0, heap_bytes);
      // Without this the compiler may drop the unread malloc/memset/free as dead code.
      __asm__ __volatile__("" : : "r"(block) : "memory");
      std::free(block);
    }
  }
  return outcome;
}

SetupOutcome place_this_thread(const ThreadPlacement& placement) {
  SetupOutcome outcome;
  apply_name(placement, outcome);
  apply_affinity(placement, outcome);
  apply_scheduler(placement, outcome);
  return outcome;
}

int available_cpus() {
  cpu_set_t set;
  if (!allowed_cpus(set)) return 1;
  return CPU_COUNT(&set);
}

}  // namespace dartcatch::rt
