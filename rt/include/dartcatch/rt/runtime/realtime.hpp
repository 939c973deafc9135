#pragma once
// Real-time set-up of the process and its threads, in one place: memory locked and pre-faulted,
// SCHED_FIFO priorities and CPU affinity per thread. Where the system does not permit a step
// (no CAP_SYS_NICE, RLIMIT_MEMLOCK, a CPU that does not exist) the outcome says so in words and
// the run goes on degraded; nothing here fails the process. Called at start-up, never per frame.
#include <cstddef>
#include <string>
#include <vector>

namespace dartcatch::rt {

// Where and how one thread runs.
struct ThreadPlacement {
  std::string name;       // shown by top/ps (truncated to 15 characters)
  int priority = 0;       // 1..99: SCHED_FIFO at that priority; 0: the normal scheduler
  std::vector<int> cpus;  // allowed CPUs; empty: any
};

struct SetupOutcome {
  bool ok = true;                     // everything asked for was applied
  std::vector<std::string> warnings;  // one sentence per step that was not, with the reason
};

// mlockall(MCL_CURRENT | MCL_FUTURE) and touching `stack_bytes` of the calling thread's stack
// and `heap_bytes` of heap (then freed), so later page faults do not stall the hot path.
SetupOutcome lock_and_prefault_memory(std::size_t stack_bytes = 256 * 1024, std::size_t heap_bytes = 0);

// Applies `placement` to the calling thread (name, affinity, scheduler). Call it first thing in
// each pipeline thread.
SetupOutcome place_this_thread(const ThreadPlacement& placement);

// How many CPUs this process may run on (for validating configured CPU lists).
int available_cpus();

}  // namespace dartcatch::rt
