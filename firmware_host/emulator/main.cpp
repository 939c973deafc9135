// dartcatch-trigger-emulator: the USB trigger controller as a Linux USB gadget. It is what the
// VM tests talk to (dummy_hcd + FunctionFS) and the reference for the firmware: everything the
// protocol does is the portable DeviceCore; this file only moves bytes between it and
// FunctionFS, and gives it a clock = CLOCK_MONOTONIC * (1 + drift) + offset.
//
// Two threads: the main one reads ep0 events (enable/disable, vendor SETUP packets) and answers
// them; the streamer makes the due pulses (DeviceCore::tick) and writes their records to the
// bulk IN endpoint. One mutex around the core: this is a test device, not a hot path.
#include <endian.h>
#include <linux/usb/functionfs.h>
#include <pthread.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <mutex>
#include <thread>

#include "dartcatch/firmware_host/protocol/device_core.hpp"
#include "gadget.hpp"
#include "options.hpp"

namespace {

using namespace dartcatch::firmware_host;
namespace proto = dartcatch::firmware_host::protocol;

std::atomic<bool> g_quit{false};
std::atomic<bool> g_streamer_done{false};
void on_signal(int) { g_quit.store(true); }
void on_wake(int) {}  // SIGUSR1: only to end a blocking bulk write with EINTR

std::int64_t host_now_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

class DeviceClock {
 public:
  DeviceClock(double drift_ppm, std::int64_t offset_ns) : drift_(drift_ppm * 1e-6), offset_(offset_ns) {}
  std::int64_t now() const { return at(host_now_ns()); }
  std::int64_t at(std::int64_t host_ns) const {
    return host_ns + static_cast<std::int64_t>(std::llround(static_cast<double>(host_ns) * drift_)) + offset_;
  }
  std::int64_t host_of(std::int64_t device_ns) const {
    return static_cast<std::int64_t>(std::llround(static_cast<double>(device_ns - offset_) / (1.0 + drift_)));
  }

 private:
  double drift_;
  std::int64_t offset_;
};

struct Shared {
  std::mutex mutex;
  std::condition_variable wake;
  proto::DeviceCore core;
  bool enabled = false;  // the host selected our configuration (FUNCTIONFS_ENABLE)
  explicit Shared(const proto::DeviceIdentity& id) : core(id) {}
};

void stream(Shared& shared, const DeviceClock& clock, int ep_in) {
  std::uint8_t buffer[512];  // the high-speed bulk packet: 16 records
  while (!g_quit.load()) {
    std::size_t n = 0;
    std::int64_t next_device_ns = -1;
    {
      std::unique_lock lock(shared.mutex);
      if (!shared.enabled || (shared.core.state() != proto::DeviceState::running && shared.core.queued() == 0)) {
        shared.wake.wait_for(lock, std::chrono::milliseconds(50));
        continue;
      }
      shared.core.tick(clock.now());
      n = shared.core.take_records(proto::Out(buffer, sizeof buffer));
      next_device_ns = shared.core.next_pulse_ns();
    }
    if (n == 0) {
      if (next_device_ns < 0) continue;
      // Sleep to the next pulse, at most 20 ms (a STOP or an unplug may come first).
      const std::int64_t wake_ns = std::min(clock.host_of(next_device_ns), host_now_ns() + 20'000'000);
      timespec ts{static_cast<time_t>(wake_ns / 1'000'000'000), static_cast<long>(wake_ns % 1'000'000'000)};
      clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
      continue;
    }
    // Blocks until the host takes the packet. Fails when the host goes away mid-write (the
    // records of that run are lost with it; the host restarts with a new session).
    if (::write(ep_in, buffer, n) < 0 && errno != EINTR)
      std::fprintf(stderr, "dartcatch-trigger-emulator: bulk IN write: %s\n", std::strerror(errno));
  }
}

void handle_setup(Shared& shared, const DeviceClock& clock, int ep0, const usb_ctrlrequest& request, std::int64_t stamp) {
  const proto::SetupPacket setup{request.bRequestType, request.bRequest, le16toh(request.wValue), le16toh(request.wIndex),
                                 le16toh(request.wLength)};
  std::uint8_t reply[proto::kMaxMessageSize];
  proto::SetupResult result;
  {
    std::lock_guard lock(shared.mutex);
    result = shared.core.on_setup(setup, stamp, proto::Out(reply, sizeof reply));
  }
  const bool in = (setup.request_type & 0x80) != 0;
  switch (result.action) {
    case proto::SetupAction::reply:
      if (::write(ep0, reply, std::min<std::size_t>(result.reply_size, setup.length)) < 0)
        std::fprintf(stderr, "dartcatch-trigger-emulator: ep0 reply: %s\n", std::strerror(errno));
      break;
    case proto::SetupAction::read_data: {
      std::uint8_t data[proto::kMaxMessageSize];
      const ssize_t got = ::read(ep0, data, std::min<std::size_t>(setup.length, sizeof data));
      if (got < 0) {
        std::fprintf(stderr, "dartcatch-trigger-emulator: ep0 data: %s\n", std::strerror(errno));
        break;
      }
      {
        std::lock_guard lock(shared.mutex);
        shared.core.on_data(setup, proto::In(data, static_cast<std::size_t>(got)), clock.now());
      }
      shared.wake.notify_all();
      break;
    }
    case proto::SetupAction::stall:
      // FunctionFS stalls ep0 on a read during an IN request and on a write during an OUT one.
      if (in) {
        [[maybe_unused]] ssize_t r = ::read(ep0, reply, 0);
      } else {
        [[maybe_unused]] ssize_t r = ::write(ep0, reply, 0);
      }
      break;
  }
}

}  // namespace

int main(int argc, char** argv) {
  int exit_code = 0;
  const auto options = emulator::parse_options(argc, argv, exit_code);
  if (!options) return exit_code;

  proto::DeviceIdentity identity;
  identity.protocol_version = static_cast<std::uint8_t>(options->protocol_version);
  identity.outputs = static_cast<std::uint8_t>(options->outputs);
  std::strncpy(identity.firmware.data(), options->firmware.c_str(), identity.firmware.size() - 1);
  const DeviceClock clock(options->drift_ppm, options->clock_offset_ns);
  Shared shared(identity);

  // SIGINT/SIGTERM end the ep0 read with EINTR (no SA_RESTART); only the main thread takes them.
  struct sigaction sa{};
  sa.sa_handler = on_signal;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  emulator::Gadget gadget;
  std::string error;
  if (!gadget.create(*options, error)) {
    std::fprintf(stderr, "dartcatch-trigger-emulator: %s\n", error.c_str());
    return 1;
  }
  struct sigaction wake{};
  wake.sa_handler = on_wake;
  sigaction(SIGUSR1, &wake, nullptr);
  std::thread streamer([&] {
    stream(shared, clock, gadget.ep_in());
    g_streamer_done.store(true);
  });
  pthread_sigmask(SIG_UNBLOCK, &signals, nullptr);
  std::printf("dartcatch-trigger-emulator: serial %s, protocol version %d, %04x:%04x, bound to UDC %s as %s; device clock = "
              "CLOCK_MONOTONIC * (1 %+.3f ppm) %+lld ns\n",
              options->serial.c_str(), options->protocol_version, options->vendor_id, options->product_id, gadget.udc().c_str(),
              gadget.path().c_str(), options->drift_ppm, static_cast<long long>(options->clock_offset_ns));
  std::fflush(stdout);

  usb_functionfs_event events[4];
  while (!g_quit.load()) {
    const ssize_t got = ::read(gadget.ep0(), events, sizeof events);
    const std::int64_t stamp = clock.now();  // a PING is answered with the time its SETUP arrived
    if (got < 0) {
      if (errno == EINTR) continue;
      std::fprintf(stderr, "dartcatch-trigger-emulator: ep0: %s\n", std::strerror(errno));
      break;
    }
    for (std::size_t i = 0; i < static_cast<std::size_t>(got) / sizeof events[0]; ++i) {
      switch (events[i].type) {
        case FUNCTIONFS_ENABLE: {
          std::lock_guard lock(shared.mutex);
          shared.enabled = true;
          std::printf("dartcatch-trigger-emulator: host enabled the interface\n");
          break;
        }
        case FUNCTIONFS_DISABLE:
        case FUNCTIONFS_UNBIND: {
          // Unplugged or reset: start again as after power-up.
          std::lock_guard lock(shared.mutex);
          shared.enabled = false;
          shared.core.reset();
          std::printf("dartcatch-trigger-emulator: %s\n", events[i].type == FUNCTIONFS_DISABLE ? "disabled" : "unbound");
          break;
        }
        case FUNCTIONFS_SETUP: handle_setup(shared, clock, gadget.ep0(), events[i].u.setup, stamp); break;
        default: break;
      }
      std::fflush(stdout);
      shared.wake.notify_all();
    }
  }
  g_quit.store(true);
  shared.wake.notify_all();
  // The streamer may sit in a bulk write the host never takes: SIGUSR1 ends it (repeated, in
  // case it was between two writes when the first one came).
  while (!g_streamer_done.load()) {
    pthread_kill(streamer.native_handle(), SIGUSR1);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  streamer.join();
  std::printf("dartcatch-trigger-emulator: stopped\n");
  return 0;
}
