// The USB trigger controller for real, inside the QEMU VM (tests/vm, group usb): the emulator
// (dartcatch-trigger-emulator, a FunctionFS gadget on dummy_hcd's device side) enumerates on
// dummy_hcd's host side, and the libusb driver talks to it as to the board. Each test starts its
// own emulator and stops it at the end (one UDC: one device at a time).
#include <gtest/gtest.h>
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <libusb.h>

#include "dartcatch/firmware_host/protocol/messages.hpp"
#include "dartcatch/firmware_host/usb_trigger.hpp"

extern char** environ;

namespace {

using namespace dartcatch;
using namespace dartcatch::firmware_host;
using Clock = std::chrono::steady_clock;
namespace fs = std::filesystem;

std::string only_udc() {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator("/sys/class/udc")) names.push_back(e.path().filename().string());
  return names.size() == 1 ? names[0] : "";
}

void write_file(const std::string& path, const std::string& text) {
  std::ofstream f(path);
  f << text;
  f.flush();
  ASSERT_TRUE(f.good()) << "write '" << text << "' to " << path;
}

std::string read_file(const std::string& path) {
  std::ifstream f(path);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

// One emulator process, its output in /tmp/emulator-<serial>.log.
class Emulator {
 public:
  explicit Emulator(const std::string& serial, std::vector<std::string> extra = {}) : serial_(serial) {
    log_ = "/tmp/emulator-" + serial + ".log";
    std::vector<std::string> args = {"dartcatch-trigger-emulator", "--serial", serial};
    args.insert(args.end(), extra.begin(), extra.end());
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 1, log_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&actions, 1, 2);
    if (posix_spawnp(&pid_, argv[0], &actions, nullptr, argv.data(), environ) != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&actions);
  }
  ~Emulator() {
    if (pid_ <= 0) return;
    kill(pid_, SIGTERM);
    int status = 0;
    for (int i = 0; i < 200; ++i) {
      if (waitpid(pid_, &status, WNOHANG) == pid_) return;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    kill(pid_, SIGKILL);
    waitpid(pid_, &status, 0);
  }
  bool running() const { return pid_ > 0 && waitpid(pid_, nullptr, WNOHANG) == 0; }
  std::string log() const { return read_file(log_); }
  std::string udc_file() const { return "/sys/kernel/config/usb_gadget/dctrig-" + serial_ + "/UDC"; }

  // Until the host sees it (enumeration under emulation takes a second or two).
  std::optional<UsbTriggerInfo> wait_listed(UsbTriggerConfig match) const {
    match.serial = serial_;
    const auto until = Clock::now() + std::chrono::seconds(30);
    while (Clock::now() < until && running()) {
      auto list = list_usb_triggers(match);
      if (list && !list->empty() && (*list)[0].protocol_version != 0) return (*list)[0];
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    return std::nullopt;
  }

 private:
  std::string serial_;
  std::string log_;
  pid_t pid_ = -1;
};

// Events until `count` arrived or `seconds` passed.
std::vector<trigger::TriggerEvent> collect(trigger::TriggerSource& source, std::size_t count, int seconds) {
  std::vector<trigger::TriggerEvent> out;
  out.reserve(count);
  const auto until = Clock::now() + std::chrono::seconds(seconds);
  trigger::TriggerEvent e;
  while (out.size() < count && Clock::now() < until) {
    if (source.poll_event(e)) {
      out.push_back(e);
    } else {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  }
  return out;
}

bool wait_state(const trigger::TriggerSource& source, trigger::TriggerState state, int seconds) {
  const auto until = Clock::now() + std::chrono::seconds(seconds);
  while (Clock::now() < until) {
    if (source.status().state == state) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return false;
}

void expect_in_order(const std::vector<trigger::TriggerEvent>& events, std::int64_t first_sequence, std::int64_t period_ns) {
  for (std::size_t i = 0; i < events.size(); ++i) {
    ASSERT_EQ(events[i].sequence, first_sequence + static_cast<std::int64_t>(i)) << "event " << i;
    EXPECT_EQ(events[i].source, trigger::TriggerSourceKind::usb_controller);
    EXPECT_EQ(events[i].quality, trigger::TimestampQuality::device_mapped);
    EXPECT_GT(events[i].uncertainty_ns, 0);
    if (i == 0) continue;
    ASSERT_EQ(events[i].device_ns - events[i - 1].device_ns, period_ns) << "event " << i;
    ASSERT_GT(events[i].host_ns, events[i - 1].host_ns) << "event " << i;
  }
}

TEST(VmUsb, EmulatorEnumeratesIsListedAndRefusesAnOutputItLacks) {
  Emulator emulator("DCLIST", {"--outputs", "2", "--firmware", "emulator-list-test"});
  const auto info = emulator.wait_listed({});
  ASSERT_TRUE(info.has_value()) << emulator.log();
  EXPECT_EQ(info->vendor_id, 0x1209);
  EXPECT_EQ(info->product_id, 0x0001);
  EXPECT_EQ(info->serial, "DCLIST");
  EXPECT_EQ(info->product, "dartcatch trigger emulator");
  EXPECT_EQ(info->protocol_version, 1u);
  EXPECT_EQ(info->firmware, "emulator-list-test");
  EXPECT_FALSE(info->bus_port.empty());
  std::printf("listed: %04x:%04x serial %s product '%s' at %s, protocol %u, firmware '%s'\n", info->vendor_id, info->product_id,
              info->serial.c_str(), info->product.c_str(), info->bus_port.c_str(), info->protocol_version, info->firmware.c_str());

  UsbTriggerConfig other;
  other.serial = "NOSUCH";
  auto none = open_usb_trigger(other);
  ASSERT_FALSE(none.has_value());
  EXPECT_NE(none.error().message.find("serial NOSUCH"), std::string::npos) << none.error().message;

  auto source = open_usb_trigger({});  // the only one present
  ASSERT_TRUE(source.has_value()) << source.error().message;
  EXPECT_EQ((*source)->name(), "usb 1209:0001 serial DCLIST");
  trigger::TriggerSettings settings;
  settings.rate_hz = 100;
  settings.outputs[3] = {true, 0, 0};
  auto refused = (*source)->start(settings);
  ASSERT_FALSE(refused.has_value());
  EXPECT_NE(refused.error().message.find("output 3"), std::string::npos) << refused.error().message;
  EXPECT_NE(refused.error().message.find("2 output(s)"), std::string::npos) << refused.error().message;
  settings.outputs[3] = {};
  settings.rate_hz = 0;
  EXPECT_FALSE((*source)->start(settings).has_value());
  EXPECT_EQ((*source)->status().state, trigger::TriggerState::stopped);
}

TEST(VmUsb, StreamsEventsWithoutLossAndTheClockFitMatchesTheEmulatorsClock) {
  // The emulator's clock: device = host * (1 + D) + O; so host = device / (1 + D) - O / (1 + D).
  const double D = 500e-6;
  const double O = 123'456'789'012.0;
  Emulator emulator("DCSTREAM", {"--drift-ppm", "500", "--clock-offset-ns", "123456789012"});
  ASSERT_TRUE(emulator.wait_listed({}).has_value()) << emulator.log();
  UsbTriggerConfig config;
  config.serial = "DCSTREAM";
  config.ping_rate_hz = 20;
  auto source = open_usb_trigger(config);
  ASSERT_TRUE(source.has_value()) << source.error().message;
  trigger::TriggerSettings settings;
  settings.rate_hz = 500;
  settings.pulse_width_ns = 200'000;
  ASSERT_TRUE((*source)->start(settings).has_value());
  EXPECT_EQ((*source)->status().state, trigger::TriggerState::running);

  const std::size_t wanted = 3000;  // 6 s: the fit's window spans most of it
  const auto events = collect(**source, wanted, 40);
  const trigger::TriggerStatus status = (*source)->status();
  (*source)->stop();
  ASSERT_GE(events.size(), wanted) << emulator.log();
  expect_in_order(events, 0, 2'000'000);
  EXPECT_EQ(status.counters.sequence_gaps, 0u);
  EXPECT_EQ(status.counters.overflow_dropped, 0u);
  EXPECT_EQ(status.counters.disconnects, 0u);

  ASSERT_TRUE(status.clock_sync.has_value());
  const trigger::ClockSyncStatus& c = *status.clock_sync;
  std::printf("clock sync: converged %d, %u pings, %u outliers, offset %.0f ns, drift %.3f ppm, residual %.0f ns, last rtt %lld ns, "
              "mapping bound %.0f ns, drift bound %.3f ppm\n",
              c.converged, c.pings, c.outliers, c.offset_ns, c.drift_ppm, c.residual_ns, static_cast<long long>(c.last_ping_round_trip_ns),
              c.mapping_bound_ns, c.drift_bound_ppm);
  ASSERT_TRUE(c.converged);
  EXPECT_GT(c.residual_ns, 0.0);
  const double true_drift_ppm = (1.0 / (1.0 + D) - 1.0) * 1e6;
  const double true_offset = -O / (1.0 + D);
  const auto true_host = [&](std::int64_t device) { return (static_cast<double>(device) - O) / (1.0 + D); };
  // The bounds are the fit's own, from causality (each ping's device stamp lies between the
  // host's send and receive) - not tuned to this machine's timings.
  EXPECT_NEAR(c.drift_ppm, true_drift_ppm, c.drift_bound_ppm);
  const std::int64_t last = events.back().device_ns;
  const double fitted_last = static_cast<double>(last) * (1.0 + c.drift_ppm * 1e-6) + c.offset_ns;
  // The last event is at most one ping period (50 ms) past the fit's window.
  const double bound_last = c.mapping_bound_ns + c.drift_bound_ppm * 1e-6 * 50e6;
  EXPECT_NEAR(fitted_last, true_host(last), bound_last);
  // The offset is the line at device time 0: the same bound, carried over the distance to 0.
  EXPECT_NEAR(c.offset_ns, true_offset, c.mapping_bound_ns + c.drift_bound_ppm * 1e-6 * static_cast<double>(last));
  // Every event's host time, mapped by the fit of its moment (offset-only for the first 2 s).
  double worst = 0.0;
  for (const auto& e : events) worst = std::max(worst, std::fabs(static_cast<double>(e.host_ns) - true_host(e.device_ns)));
  std::printf("fitted drift error %.3f ppm (bound %.3f); last event mapped %.0f ns off (bound %.0f); worst event %.0f ns off; "
              "%zu events\n",
              c.drift_ppm - true_drift_ppm, c.drift_bound_ppm, fitted_last - true_host(last), bound_last, worst, events.size());
  // A gross-error check only (a wrong sign or unit would be off by seconds); the precise checks
  // are the bounds above. Before the fit spans 2 s it is an offset only: 500 ppm over up to 3 s
  // is 1.5 ms, plus half a kept round trip (up to ~20 ms seen on a loaded host).
  EXPECT_LT(worst, 25e6);
}

TEST(VmUsb, UnplugAndReplugRecoverAndStreamingResumes) {
  Emulator emulator("DCPLUG");
  ASSERT_TRUE(emulator.wait_listed({}).has_value()) << emulator.log();
  const std::string udc = only_udc();
  ASSERT_FALSE(udc.empty());
  UsbTriggerConfig config;
  config.serial = "DCPLUG";
  auto source = open_usb_trigger(config);
  ASSERT_TRUE(source.has_value()) << source.error().message;
  trigger::TriggerSettings settings;
  settings.rate_hz = 200;
  ASSERT_TRUE((*source)->start(settings).has_value());
  const auto before = collect(**source, 200, 20);
  ASSERT_EQ(before.size(), 200u);
  expect_in_order(before, 0, 5'000'000);

  write_file(emulator.udc_file(), "\n");  // unplug
  ASSERT_TRUE(wait_state(**source, trigger::TriggerState::disconnected, 20)) << emulator.log();
  trigger::TriggerStatus s = (*source)->status();
  EXPECT_EQ(s.counters.disconnects, 1u);
  EXPECT_NE(std::string(s.last_error), "");
  std::printf("unplugged: state %s, last error '%s'\n", trigger::to_string(s.state), s.last_error);
  std::vector<trigger::TriggerEvent> tail = collect(**source, 100000, 1);  // what arrived before the unplug

  write_file(emulator.udc_file(), udc);  // replug
  ASSERT_TRUE(wait_state(**source, trigger::TriggerState::running, 30)) << emulator.log();
  const auto after = collect(**source, 200, 20);
  s = (*source)->status();
  (*source)->stop();
  ASSERT_EQ(after.size(), 200u) << emulator.log();
  EXPECT_EQ(s.counters.disconnects, 1u);
  EXPECT_EQ(s.counters.reconnects, 1u);
  EXPECT_STREQ(s.last_error, "");
  // The sequence goes on where it left off; time goes on forwards.
  const auto show = [](const char* what, const std::vector<trigger::TriggerEvent>& v) {
    for (std::size_t i = 0; i < v.size(); ++i)
      if (i < 3 || i + 3 >= v.size() || (i > 0 && v[i].device_ns - v[i - 1].device_ns != 5'000'000))
        std::printf("%s[%zu]: sequence %lld device %lld host %lld\n", what, i, static_cast<long long>(v[i].sequence),
                    static_cast<long long>(v[i].device_ns), static_cast<long long>(v[i].host_ns));
  };
  show("before", before);
  show("tail", tail);
  show("after", after);
  std::printf("--- emulator ---\n%s", emulator.log().c_str());
  std::vector<trigger::TriggerEvent> all = before;
  all.insert(all.end(), tail.begin(), tail.end());
  for (std::size_t i = 1; i < all.size(); ++i) ASSERT_EQ(all[i].sequence, all[i - 1].sequence + 1);
  EXPECT_EQ(after.front().sequence, all.back().sequence + 1);
  EXPECT_GT(after.front().host_ns, all.back().host_ns);
  for (std::size_t i = 1; i < after.size(); ++i) {
    ASSERT_EQ(after[i].sequence, after[i - 1].sequence + 1);
    ASSERT_EQ(after[i].device_ns - after[i - 1].device_ns, 5'000'000);
  }
  std::printf("replugged: %zu events before, %zu after the replug (sequence %lld on), %llu disconnect(s), %llu reconnect(s)\n",
              all.size(), after.size(), static_cast<long long>(after.front().sequence),
              static_cast<unsigned long long>(s.counters.disconnects), static_cast<unsigned long long>(s.counters.reconnects));
}

TEST(VmUsb, AnotherProtocolVersionIsRefusedClearly) {
  Emulator emulator("DCV2", {"--protocol-version", "2", "--firmware", "future-firmware 2.0"});
  UsbTriggerConfig config;
  config.serial = "DCV2";
  const auto info = emulator.wait_listed(config);
  ASSERT_TRUE(info.has_value()) << emulator.log();
  EXPECT_EQ(info->protocol_version, 2u);  // listing still says which version it speaks
  auto source = open_usb_trigger(config);
  ASSERT_FALSE(source.has_value());
  const std::string& m = source.error().message;
  std::printf("refused: %s\n", m.c_str());
  EXPECT_NE(m.find("serial DCV2"), std::string::npos) << m;
  EXPECT_NE(m.find("protocol version 2"), std::string::npos) << m;
  EXPECT_NE(m.find("this host speaks version 1"), std::string::npos) << m;
  EXPECT_NE(m.find("future-firmware 2.0"), std::string::npos) << m;
}

// The device side of refusals, over the real bus: what the emulator (DeviceCore behind
// FunctionFS) does with requests the driver never sends.
TEST(VmUsb, MalformedRequestsAreStalledOrRefusedWithTheReasonInTheStatus) {
  namespace proto = dartcatch::firmware_host::protocol;
  Emulator emulator("DCRAW");
  ASSERT_TRUE(emulator.wait_listed({}).has_value()) << emulator.log();
  libusb_context* ctx = nullptr;
  ASSERT_EQ(libusb_init(&ctx), 0);
  libusb_device_handle* h = libusb_open_device_with_vid_pid(ctx, 0x1209, 0x0001);
  ASSERT_NE(h, nullptr);
  ASSERT_EQ(libusb_claim_interface(h, 0), 0);
  const auto status = [&] {
    std::uint8_t buf[proto::kStatusReplySize];
    const int n = libusb_control_transfer(h, proto::kRequestTypeIn, static_cast<std::uint8_t>(proto::Request::get_status), 0, 0, buf,
                                          sizeof buf, 3000);
    proto::StatusReply s;
    EXPECT_EQ(n, static_cast<int>(sizeof buf));
    EXPECT_EQ(proto::decode(proto::In(buf, sizeof buf), s), proto::ProtocolError::ok);
    return s;
  };
  std::uint8_t buf[64] = {};
  // Unknown request: STALL, reason in the status.
  EXPECT_EQ(libusb_control_transfer(h, proto::kRequestTypeIn, 0x7E, 0, 0, buf, 8, 3000), LIBUSB_ERROR_PIPE);
  proto::StatusReply s = status();
  EXPECT_EQ(s.last_request, 0x7E);
  EXPECT_EQ(s.last_result, proto::ProtocolError::unknown_request);
  // Wrong wLength: STALL at SETUP time.
  EXPECT_EQ(libusb_control_transfer(h, proto::kRequestTypeOut, static_cast<std::uint8_t>(proto::Request::configure), 0, 0, buf, 63, 3000),
            LIBUSB_ERROR_PIPE);
  EXPECT_EQ(status().last_result, proto::ProtocolError::bad_setup_length);
  // A corrupt payload: the data stage is acknowledged, the status says why it was not taken.
  proto::Configure c;
  c.period_ns = 10'000'000;
  c.pulse_width_ns = 100'000;
  c.enable_mask = 1;
  ASSERT_EQ(proto::encode(c, proto::Out(buf, sizeof buf)), proto::kConfigureSize);
  buf[20] ^= 0x40;
  EXPECT_EQ(libusb_control_transfer(h, proto::kRequestTypeOut, static_cast<std::uint8_t>(proto::Request::configure), 0, 0, buf,
                                    proto::kConfigureSize, 3000),
            static_cast<int>(proto::kConfigureSize));
  s = status();
  EXPECT_EQ(s.last_result, proto::ProtocolError::bad_crc);
  EXPECT_EQ(s.state, proto::DeviceState::idle);
  // START before a valid CONFIGURE.
  ASSERT_EQ(proto::encode(proto::Start{1}, proto::Out(buf, sizeof buf)), proto::kStartSize);
  libusb_control_transfer(h, proto::kRequestTypeOut, static_cast<std::uint8_t>(proto::Request::start), 0, 0, buf, proto::kStartSize, 3000);
  EXPECT_EQ(status().last_result, proto::ProtocolError::not_configured);
  // And a good one is taken.
  ASSERT_EQ(proto::encode(c, proto::Out(buf, sizeof buf)), proto::kConfigureSize);
  libusb_control_transfer(h, proto::kRequestTypeOut, static_cast<std::uint8_t>(proto::Request::configure), 0, 0, buf,
                          proto::kConfigureSize, 3000);
  s = status();
  EXPECT_EQ(s.last_result, proto::ProtocolError::ok);
  EXPECT_EQ(s.state, proto::DeviceState::configured);
  EXPECT_EQ(s.command_count, 5u);
  libusb_release_interface(h, 0);
  libusb_close(h);
  libusb_exit(ctx);
}


}  // namespace
