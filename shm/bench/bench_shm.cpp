// bench_shm: descriptor round-trip latency (median, p99, p99.9) and throughput of the project's
// rings next to boost::lockfree::spsc_queue (threads), a pipe, an eventfd and a Unix socket
// (processes). One run, one machine, so the numbers compare. Usage: bench_shm [--json FILE]
#include <algorithm>
#include <atomic>
#include <boost/lockfree/spsc_queue.hpp>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <new>
#include <string>
#include <sys/eventfd.h>
#include <sys/mman.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>
#include <vector>

#include "dartcatch/shm/publisher.hpp"
#include "dartcatch/shm/spsc_ring.hpp"
#include "dartcatch/shm/subscriber.hpp"

namespace {

using dartcatch::shm::SpscRing;
using Clock = std::chrono::steady_clock;

constexpr int kSpinRoundTrips = 200'000;     // lock-free cases
constexpr int kSyscallRoundTrips = 40'000;   // pipe / eventfd / socket
constexpr int kWarmup = 2'000;
constexpr std::uint64_t kThroughputItems = 20'000'000;
constexpr std::uint32_t kRingCapacity = 1024;
constexpr std::uint64_t kStop = ~0ull;

struct Stats {
  double median_us = 0, p99_us = 0, p999_us = 0;
};

Stats summarise(std::vector<std::int64_t>& ns) {
  std::sort(ns.begin(), ns.end());
  auto at = [&](double q) { return static_cast<double>(ns[static_cast<std::size_t>(q * static_cast<double>(ns.size() - 1))]) / 1000.0; };
  return {at(0.5), at(0.99), at(0.999)};
}

// Times `n` round trips of `once()` after a warm-up.
template <class F>
Stats time_round_trips(int n, F&& once) {
  for (int i = 0; i < kWarmup; ++i) once(static_cast<std::uint64_t>(i));
  std::vector<std::int64_t> ns(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const auto t0 = Clock::now();
    once(static_cast<std::uint64_t>(i));
    ns[static_cast<std::size_t>(i)] = std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now() - t0).count();
  }
  return summarise(ns);
}

struct RingPair {  // ping and pong rings in one block of (possibly shared) memory
  SpscRing<std::uint64_t>* ping;
  SpscRing<std::uint64_t>* pong;
};

std::size_t ring_pair_bytes() { return 2 * SpscRing<std::uint64_t>::bytes_for(kRingCapacity); }

RingPair make_rings(void* memory) {
  auto* base = static_cast<std::byte*>(memory);
  return {SpscRing<std::uint64_t>::construct_at(base, kRingCapacity),
          SpscRing<std::uint64_t>::construct_at(base + SpscRing<std::uint64_t>::bytes_for(kRingCapacity), kRingCapacity)};
}

void ring_echo(RingPair r) {
  std::uint64_t v = 0;
  for (;;) {
    while (!r.ping->try_pop(v)) {
    }
    while (!r.pong->try_push(v)) {
    }
    if (v == kStop) return;
  }
}

void ring_round_trip(RingPair r, std::uint64_t v) {
  while (!r.ping->try_push(v)) {
  }
  std::uint64_t back = 0;
  while (!r.pong->try_pop(back)) {
  }
}

Stats rings_thread_rt() {
  void* memory = ::operator new(ring_pair_bytes(), std::align_val_t{64});
  const RingPair r = make_rings(memory);
  std::thread echo(ring_echo, r);
  const Stats s = time_round_trips(kSpinRoundTrips, [&](std::uint64_t v) { ring_round_trip(r, v); });
  ring_round_trip(r, kStop);
  echo.join();
  ::operator delete(memory, std::align_val_t{64});
  return s;
}

Stats rings_process_rt() {
  void* memory = mmap(nullptr, ring_pair_bytes(), PROT_READ | PROT_WRITE, MAP_SHARED | MAP_ANONYMOUS, -1, 0);
  const RingPair r = make_rings(memory);
  const pid_t child = fork();
  if (child == 0) {
    ring_echo(r);
    _exit(0);
  }
  const Stats s = time_round_trips(kSpinRoundTrips, [&](std::uint64_t v) { ring_round_trip(r, v); });
  ring_round_trip(r, kStop);
  waitpid(child, nullptr, 0);
  munmap(memory, ring_pair_bytes());
  return s;
}

// The whole frame-channel path: loan, publish, take, release — both directions.
Stats channel_thread_rt() {
  dartcatch::shm::SegmentConfig c;
  c.slot_count = 8;
  c.max_frame_bytes = 4096;
  c.max_readers = 1;
  c.reader_ring_capacity = 8;
  const std::string down = "/dartcatch-bench-down-" + std::to_string(getpid());
  const std::string up = "/dartcatch-bench-up-" + std::to_string(getpid());
  auto ping = dartcatch::shm::Publisher::create(down, c);
  auto pong = dartcatch::shm::Publisher::create(up, c);
  if (!ping || !pong) return {};
  auto ping_in = dartcatch::shm::Subscriber::attach(down);
  auto pong_in = dartcatch::shm::Subscriber::attach(up);
  if (!ping_in || !pong_in) return {};
  std::atomic<bool> stop{false};
  std::thread echo([&] {
    while (!stop.load(std::memory_order_relaxed)) {
      auto s = ping_in->take();
      if (!s) continue;
      const std::uint64_t seq = s->header().trigger_sequence;
      (void)s->release();
      for (;;) {
        auto l = pong->loan();
        if (!l) continue;
        l->header().trigger_sequence = seq;
        pong->publish(std::move(*l));
        break;
      }
    }
  });
  const Stats s = time_round_trips(kSpinRoundTrips, [&](std::uint64_t v) {
    for (;;) {
      auto l = ping->loan();
      if (!l) continue;
      l->header().trigger_sequence = v;
      ping->publish(std::move(*l));
      break;
    }
    for (;;) {
      auto r = pong_in->take();
      if (r) break;
    }
  });
  stop.store(true);
  echo.join();
  return s;
}

Stats boost_spsc_thread_rt() {
  using Queue = boost::lockfree::spsc_queue<std::uint64_t, boost::lockfree::capacity<kRingCapacity>>;
  auto* ping = new Queue();
  auto* pong = new Queue();
  std::thread echo([&] {
    std::uint64_t v = 0;
    for (;;) {
      while (!ping->pop(v)) {
      }
      while (!pong->push(v)) {
      }
      if (v == kStop) return;
    }
  });
  auto once = [&](std::uint64_t v) {
    while (!ping->push(v)) {
    }
    std::uint64_t back = 0;
    while (!pong->pop(back)) {
    }
  };
  const Stats s = time_round_trips(kSpinRoundTrips, once);
  once(kStop);
  echo.join();
  delete ping;
  delete pong;
  return s;
}

// Processes talking through two file descriptors each way (pipe, eventfd, socket).
template <class Send, class Receive>
Stats fd_process_rt(int down_w, int down_r, int up_w, int up_r, Send send, Receive receive) {
  const pid_t child = fork();
  if (child == 0) {
    for (;;) {
      const std::uint64_t v = receive(down_r);
      send(up_w, v);
      if (v == kStop) _exit(0);
    }
  }
  auto once = [&](std::uint64_t v) {
    send(down_w, v + 1);  // eventfd cannot carry 0
    (void)receive(up_r);
  };
  const Stats s = time_round_trips(kSyscallRoundTrips, once);
  send(down_w, kStop);
  (void)receive(up_r);
  waitpid(child, nullptr, 0);
  return s;
}

void send_u64(int fd, std::uint64_t v) {
  if (write(fd, &v, sizeof v) != sizeof v) _exit(3);
}
std::uint64_t receive_u64(int fd) {
  std::uint64_t v = 0;
  if (read(fd, &v, sizeof v) != sizeof v) _exit(4);
  return v;
}

Stats pipe_process_rt() {
  int down[2], up[2];
  if (pipe(down) != 0 || pipe(up) != 0) return {};
  const Stats s = fd_process_rt(down[1], down[0], up[1], up[0], send_u64, receive_u64);
  for (int fd : {down[0], down[1], up[0], up[1]}) close(fd);
  return s;
}

Stats eventfd_process_rt() {
  const int down = eventfd(0, 0), up = eventfd(0, 0);
  if (down < 0 || up < 0) return {};
  // eventfd(2) in counter mode: "kStop" is too large (max is 2^64-2), so use a sentinel.
  auto send = [](int fd, std::uint64_t v) { send_u64(fd, v == kStop ? kStop - 1 : v); };
  auto receive = [](int fd) {
    const std::uint64_t v = receive_u64(fd);
    return v == kStop - 1 ? kStop : v;
  };
  const Stats s = fd_process_rt(down, down, up, up, send, receive);
  close(down);
  close(up);
  return s;
}

Stats uds_process_rt() {
  int pair_down[2], pair_up[2];
  if (socketpair(AF_UNIX, SOCK_STREAM, 0, pair_down) != 0 || socketpair(AF_UNIX, SOCK_STREAM, 0, pair_up) != 0)
    return {};
  const Stats s = fd_process_rt(pair_down[0], pair_down[1], pair_up[0], pair_up[1], send_u64, receive_u64);
  for (int fd : {pair_down[0], pair_down[1], pair_up[0], pair_up[1]}) close(fd);
  return s;
}

// One descriptor at a time, producer thread -> consumer thread; million descriptors per second.
template <class Push, class Pop>
double throughput_mps(Push push, Pop pop) {
  const auto t0 = Clock::now();
  std::thread consumer([&] {
    std::uint64_t v = 0;
    for (std::uint64_t expected = 0; expected < kThroughputItems;)
      if (pop(v)) ++expected;
  });
  for (std::uint64_t i = 0; i < kThroughputItems; ++i)
    while (!push(i)) {
    }
  consumer.join();
  const double s = std::chrono::duration<double>(Clock::now() - t0).count();
  return static_cast<double>(kThroughputItems) / s / 1e6;
}

double rings_throughput() {
  void* memory = ::operator new(SpscRing<std::uint64_t>::bytes_for(kRingCapacity), std::align_val_t{64});
  auto* ring = SpscRing<std::uint64_t>::construct_at(memory, kRingCapacity);
  const double mps = throughput_mps([&](std::uint64_t v) { return ring->try_push(v); },
                                    [&](std::uint64_t& v) { return ring->try_pop(v); });
  ::operator delete(memory, std::align_val_t{64});
  return mps;
}

double boost_throughput() {
  auto* q = new boost::lockfree::spsc_queue<std::uint64_t, boost::lockfree::capacity<kRingCapacity>>();
  const double mps = throughput_mps([&](std::uint64_t v) { return q->push(v); }, [&](std::uint64_t& v) { return q->pop(v); });
  delete q;
  return mps;
}

}  // namespace

int main(int argc, char** argv) {
  std::string json_path;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--json") == 0 && i + 1 < argc) {
      json_path = argv[++i];
    } else {
      std::fprintf(stderr, "usage: %s [--json FILE]\n", argv[0]);
      return 2;
    }
  }
  const auto started = Clock::now();
  struct Case {
    const char* name;
    Stats stats;
  };
  std::vector<Case> cases;
  cases.push_back({"rings_thread_rt", rings_thread_rt()});
  cases.push_back({"boost_spsc_thread_rt", boost_spsc_thread_rt()});
  cases.push_back({"channel_thread_rt", channel_thread_rt()});
  cases.push_back({"rings_process_rt", rings_process_rt()});
  cases.push_back({"pipe_process_rt", pipe_process_rt()});
  cases.push_back({"eventfd_process_rt", eventfd_process_rt()});
  cases.push_back({"uds_process_rt", uds_process_rt()});
  const double rings_mps = rings_throughput();
  const double boost_mps = boost_throughput();

  std::printf("%-22s %10s %10s %10s\n", "round trip (us)", "median", "p99", "p99.9");
  for (const Case& c : cases)
    std::printf("%-22s %10.3f %10.3f %10.3f\n", c.name, c.stats.median_us, c.stats.p99_us, c.stats.p999_us);
  std::printf("%-22s %10.1f M descriptors/s\n", "rings_throughput", rings_mps);
  std::printf("%-22s %10.1f M descriptors/s\n", "boost_spsc_throughput", boost_mps);
  const double boost_median = cases[1].stats.median_us, rings_median = cases[0].stats.median_us;
  const double pipe_median = cases[4].stats.median_us;
  std::printf("rings/boost median ratio (thread) %.2f (goal <= 1.3)\n", rings_median / boost_median);
  std::printf("pipe/rings median ratio (process) %.1f (goal >= 20)\n", pipe_median / cases[3].stats.median_us);
  std::printf("total %.1f s\n", std::chrono::duration<double>(Clock::now() - started).count());

  if (!json_path.empty()) {
    std::ofstream out(json_path);
    out << "{\"cases\": {";
    for (const Case& c : cases)
      out << "\"" << c.name << "\": {\"median_us\": " << c.stats.median_us << ", \"p99_us\": " << c.stats.p99_us
          << ", \"p999_us\": " << c.stats.p999_us << "}, ";
    out << "\"rings_throughput_mps\": " << rings_mps << ", \"boost_spsc_throughput_mps\": " << boost_mps << "}}\n";
    if (!out) {
      std::fprintf(stderr, "bench_shm: cannot write %s\n", json_path.c_str());
      return 1;
    }
  }
  return 0;
}
