// SocketCAN tests that need a kernel with CAN: run inside the QEMU VM (tests/vm, group can) on
// vcan interfaces that each test creates for itself. They drive the real driver code: the
// SocketCAN port, the CAN sink with its service thread, the kernel's queues and timestamps.
#include <gtest/gtest.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <net/if.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <mutex>
#include <optional>
#include <thread>

#include "dartcatch/drivers/can/can_sink.hpp"
#include "dartcatch/drivers/can/socketcan.hpp"
#include "dartcatch/rt/pipeline/transmit_telemetry.hpp"
#include "dartcatch/shm/publisher.hpp"
#include "dbc_reader.hpp"
#include "json_value.hpp"
#include "source_tree.hpp"
#include "transmit_recorder.hpp"

namespace {

using namespace dartcatch::can;
using dartcatch::setpoint::Setpoint;
using Clock = std::chrono::steady_clock;

const ProtocolIds kIds;
// Full paths: busybox's shell prefers its own applets (a smaller ip, a tc without qdiscs) over
// programs of the same name on PATH.
const std::string kIp = "/usr/bin/ip";
const std::string kTc = "/usr/bin/tc";

void sh(const std::string& command) {
  const int rc = std::system((command + " 2>&1").c_str());
  ASSERT_EQ(rc, 0) << command;
}

// A fresh vcan interface, up.
void make_vcan(const std::string& name) {
  std::system((kIp + " link del dev " + name + " 2>/dev/null").c_str());
  sh(kIp + " link add dev " + name + " type vcan");
  sh(kIp + " link set " + name + " up");
}

std::string dbc_path() {
  if (const char* src = std::getenv("DCVM_SRC")) return std::string(src) + "/deploy/dartcatch.dbc";
  return (dartcatch::test::source_root() / "deploy" / "dartcatch.dbc").string();
}

template <class Predicate>
bool eventually(Predicate p, int seconds = 15) {
  const auto until = Clock::now() + std::chrono::seconds(seconds);
  while (Clock::now() < until) {
    if (p()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return p();
}

CanSinkConfig sink_config(const std::string& interface) {
  CanSinkConfig c;
  c.interface = interface;
  c.heartbeat_period_ns = 20'000'000;
  c.reopen_period_ns = 50'000'000;
  c.resend_period_ns = 1'000'000;
  return c;
}

std::unique_ptr<SocketCanPort> listener(const std::string& interface, std::vector<std::uint32_t> ids) {
  SocketCanOptions o;
  o.interface = interface;
  o.receive_ids = std::move(ids);
  auto port = SocketCanPort::open(o);
  EXPECT_TRUE(port.has_value()) << (port ? "" : port.error().message);
  return port ? std::move(*port) : nullptr;
}

Setpoint setpoint(std::uint32_t i, std::int64_t impact_in_ns = 800'000'000) {
  Setpoint s;
  s.sequence = i;
  s.track_id = 5;
  s.x_m = -0.4 + 0.00025 * i;
  s.y_m = 0.1 - 0.0001 * (i % 1000);
  s.cov_xx = 4e-6;
  s.cov_yy = 1e-6;
  s.made_ns = monotonic_now_ns();
  s.trigger_ns = s.made_ns - 3'000'000;
  s.t_impact_ns = s.made_ns + impact_in_ns;
  return s;
}

// Frames with `id` from `port` until `count` arrived or nothing came for `quiet_ms`.
std::vector<Received> collect(CanPort& port, std::uint32_t id, std::size_t count, int quiet_ms = 2000) {
  std::vector<Received> out;
  auto last = Clock::now();
  while (out.size() < count && Clock::now() - last < std::chrono::milliseconds(quiet_ms)) {
    port.wait(10'000'000);
    while (auto r = port.receive()) {
      if (!r->is_error && r->frame.id == id) {
        out.push_back(*r);
        last = Clock::now();
      }
    }
  }
  return out;
}

TEST(VmCan, SetpointsSentByTheDriverAreReceivedAndDecodedWithTxStamps) {
  make_vcan("dcv1");
  auto rx = listener("dcv1", {kIds.setpoint});
  ASSERT_TRUE(rx);
  CanSink sink(sink_config("dcv1"));
  auto started = sink.start();
  ASSERT_TRUE(started.has_value());
  ASSERT_FALSE(started->has_value()) << **started;
  constexpr std::uint32_t kCount = 40;
  std::vector<Setpoint> offered;
  for (std::uint32_t i = 0; i < kCount; ++i) {
    offered.push_back(setpoint(i));
    sink.offer(offered.back());
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  const auto frames = collect(*rx, kIds.setpoint, kCount);
  // Normally one frame per offer; when the service thread held the send flag (a heartbeat) and
  // was descheduled, the next offer replaced the waiting setpoint: then fewer frames, each the
  // newest, and the counters say so.
  ASSERT_FALSE(frames.empty());
  const auto c = sink.counters();
  const auto st = sink.stats();
  EXPECT_EQ(frames.size(), st.sent);
  EXPECT_EQ(st.sent + c.replaced, kCount);
  EXPECT_EQ(c.failed, 0U);
  std::size_t next = 0;  // frames arrive in offer order, none twice
  for (std::size_t k = 0; k < frames.size(); ++k) {
    const auto f = decode_setpoint(frames[k].frame, kIds.setpoint);
    ASSERT_TRUE(f.has_value()) << describe(f.error());
    std::size_t i = next;
    while (i < offered.size() && std::fabs(offered[i].x_m * 1e3 - f->x_mm) > 0.05 + 1e-9) ++i;
    ASSERT_LT(i, offered.size()) << "frame " << k << " is no offered setpoint (x " << f->x_mm << " mm)";
    next = i + 1;
    EXPECT_NEAR(f->y_mm, offered[i].y_m * 1e3, 0.05 + 1e-9) << i;
    EXPECT_EQ(f->counter, k % 16) << "the alive counter counts frames sent";
    EXPECT_EQ(f->track, 5);
    EXPECT_NEAR(f->sigma_mm, 2.0, 0.25);
    EXPECT_FALSE(f->position_clamped || f->timing_clamped);
    // Time to impact is counted from the send, which lies between the offer and the receipt.
    const double latest_ms = 1e-6 * static_cast<double>(offered[i].t_impact_ns - offered[i].made_ns);
    const double earliest_ms = 1e-6 * static_cast<double>(offered[i].t_impact_ns - frames[k].rx_ns);
    EXPECT_LE(f->time_to_impact_ms, latest_ms + 0.125) << i;
    EXPECT_GE(f->time_to_impact_ms, earliest_ms - 0.125) << i;
  }
  EXPECT_EQ(next, offered.size()) << "the newest setpoint did not go out";
  ASSERT_TRUE(eventually([&] { return sink.stats().tx_stamps >= frames.size(); }))
      << sink.stats().tx_stamps << " matched, " << sink.stats().tx_stamps_unmatched << " unmatched";
  const auto latencies = sink.trigger_to_tx_ns();
  ASSERT_EQ(latencies.size(), frames.size());
  for (const std::int64_t l : latencies) EXPECT_GT(l, 3'000'000 - 1);  // the trigger was 3 ms before the offer
  // The driver's own share: offer() -> software TX stamp (the 3 ms taken off again).
  std::vector<std::int64_t> own(latencies);
  for (auto& l : own) l -= 3'000'000;
  std::sort(own.begin(), own.end());
  std::printf("offer() -> CAN TX software stamp over %zu setpoints (TCG; not asserted): median %.1f us, max %.1f us\n",
              own.size(), 1e-3 * static_cast<double>(own[own.size() / 2]), 1e-3 * static_cast<double>(own.back()));
  EXPECT_EQ(sink.counters().offered, kCount);
  sink.stop();
}

// The kernel's transmit stamps reach the sink's TransmitListener (the pipeline's, which puts
// them into shared memory for `dartcatch latency`) on the service thread: one per stamped
// setpoint frame, with the setpoint's trigger sequence, trigger and hand-over times, in trigger
// order; the counts say sent = stamped.
TEST(VmCan, KernelTransmitStampsReachTheListenerWithTheirTriggerSequence) {
  make_vcan("dcv11");
  auto rx = listener("dcv11", {kIds.setpoint});
  ASSERT_TRUE(rx);
  CanSink sink(sink_config("dcv11"));
  dartcatch::test::TransmitRecorder recorder;
  ASSERT_TRUE(sink.set_transmit_listener(&recorder));
  auto started = sink.start();
  ASSERT_TRUE(started.has_value());
  ASSERT_FALSE(started->has_value()) << **started;
  constexpr std::uint32_t kCount = 20;
  std::vector<Setpoint> offered;
  for (std::uint32_t i = 0; i < kCount; ++i) {
    Setpoint s = setpoint(i);
    s.trigger_sequence = 1000 + 2 * i;
    offered.push_back(s);
    sink.offer(s);
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  const auto frames = collect(*rx, kIds.setpoint, kCount);
  ASSERT_FALSE(frames.empty());
  ASSERT_TRUE(eventually([&] {
    std::lock_guard lock(recorder.mutex);
    return recorder.counts.stamped >= frames.size();
  }));
  sink.stop();
  std::lock_guard lock(recorder.mutex);
  EXPECT_EQ(recorder.counts.sent, frames.size());
  EXPECT_EQ(recorder.counts.stamped, frames.size());  // vcan stamps every frame in send()
  EXPECT_EQ(recorder.counts.unmatched, 0u);
  ASSERT_EQ(recorder.stamps.size(), frames.size());
  std::string order;
  for (const auto& st : recorder.stamps) order += " " + std::to_string(st.trigger_sequence);
  SCOPED_TRACE("trigger sequences as stamped:" + order);
  std::int64_t previous = -1;
  for (std::size_t k = 0; k < recorder.stamps.size(); ++k) {
    const auto& st = recorder.stamps[k];
    const auto it = std::find_if(offered.begin(), offered.end(), [&](const Setpoint& o) { return o.trigger_sequence == st.trigger_sequence; });
    ASSERT_NE(it, offered.end()) << st.trigger_sequence;
    EXPECT_GT(st.trigger_sequence, previous) << "in trigger order";
    previous = st.trigger_sequence;
    EXPECT_EQ(st.trigger_ns, it->trigger_ns);
    EXPECT_EQ(st.handed_ns, it->made_ns);
    EXPECT_EQ(st.setpoint_sequence, it->sequence);
    // A real stamp of this frame, on the host's monotonic clock: after its trigger (3 ms before
    // the offer; the stamps are converted from CLOCK_REALTIME, so no tighter order is claimed).
    EXPECT_GT(st.transmit_ns, st.trigger_ns) << k;
    EXPECT_FALSE(st.hardware_stamp) << "vcan has no hardware stamps";
  }
}

// From the kernel's stamps to `dartcatch latency`, without the tracker (whose setpoints depend on
// how much CPU the emulated cell gets): this process plays the appliance's part — a segment, the
// pipeline's TransmitTelemetry as the CAN sink's listener — and the profiler, another process,
// reads the CAN TX ring. Its CAN TX counts equal the sink's own; nothing is lost or unmatched.
// (There are no tracker records, so the CAN TX records join no trigger: counted as unjoined.)
TEST(VmCan, ProfilerReadsTheSinksTransmitStampsFromSharedMemory) {
  make_vcan("dcv12");
  const std::string prefix = "/dcvm-cantx";
  const std::string json = "/tmp/dcvm-cantx-latency.json";
  std::remove(json.c_str());
  dartcatch::shm::SegmentConfig segment;
  segment.slot_count = 4;
  segment.max_frame_bytes = 4096;
  segment.max_readers = 1;
  segment.reader_ring_capacity = 4;
  segment.telemetry_capacity = 256;
  auto created = dartcatch::shm::Publisher::create(prefix + "-cam0", segment);
  ASSERT_TRUE(created.has_value()) << created.error().message;
  std::optional<dartcatch::shm::Publisher> publisher(std::move(*created));
  dartcatch::rt::TransmitTelemetry telemetry(publisher->can_tx(), publisher->can_tx_counters());
  publisher->can_tx_counters().active.store(1);
  CanSink sink(sink_config("dcv12"));
  ASSERT_TRUE(sink.set_transmit_listener(&telemetry));
  ASSERT_TRUE(sink.start().has_value());

  FILE* profiler = popen(("dartcatch latency --prefix " + prefix + " --wait 60 --interval 0.2 --quiet --json " + json + " 2>&1").c_str(), "r");
  ASSERT_NE(profiler, nullptr);
  ASSERT_TRUE(eventually([&] { return std::filesystem::exists(json); }, 60)) << "the profiler never attached";
  constexpr std::uint32_t kCount = 30;
  for (std::uint32_t i = 0; i < kCount; ++i) {
    Setpoint s = setpoint(i);
    s.trigger_sequence = 500 + i;
    sink.offer(s);
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  ASSERT_TRUE(eventually([&] { return sink.stats().tx_stamps >= sink.stats().sent && sink.stats().sent > 0; }));
  sink.stop();  // its last counts are in the segment now
  sink.set_transmit_listener(nullptr);
  const auto stats = sink.stats();
  const std::size_t samples = sink.trigger_to_tx_ns().size();
  publisher.reset();  // retired: the profiler reads what is left and ends
  std::string output;
  char buffer[512];
  while (fgets(buffer, sizeof buffer, profiler) != nullptr) output += buffer;
  ASSERT_EQ(pclose(profiler), 0) << output;

  std::ifstream in(json);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const dartcatch::test::JsonValue j = dartcatch::test::JsonParser::parse(text);
  std::printf("profiler's CAN TX counts: %s\n", text.substr(text.find("\"can\""), text.find('}', text.find("\"can\"")) - text.find("\"can\"") + 1).c_str());
  EXPECT_TRUE(std::get<bool>(j["stopped"].v));
  const auto& can = j["can"];
  EXPECT_TRUE(std::get<bool>(can["active"].v));
  EXPECT_EQ(can["sent"].number(), static_cast<double>(stats.sent));
  EXPECT_EQ(can["stamped"].number(), static_cast<double>(stats.tx_stamps));
  EXPECT_EQ(can["records"].number(), static_cast<double>(stats.tx_stamps));
  EXPECT_EQ(can["records_lost"].number(), 0);
  EXPECT_EQ(can["unmatched"].number(), 0);
  EXPECT_EQ(can["without_stamp"].number(), 0);  // vcan stamps every frame
  EXPECT_GT(stats.tx_stamps, 0u);
  const auto& trigger_to_tx = j["stages"]["trigger_to_can_tx"]["since_start"];
  EXPECT_EQ(trigger_to_tx["count"].number(), static_cast<double>(samples));  // the run summary's samples
  EXPECT_EQ(j["stages"]["setpoint_to_can_tx"]["since_start"]["count"].number(), static_cast<double>(samples));
  EXPECT_GT(trigger_to_tx["p50_us"].number(), 3000.0 - 1.0);  // the trigger was 3 ms before the offer
}

TEST(VmCan, CanFdSetpointsCarryTheExtension) {
  make_vcan("dcv9");
  sh(kIp + " link set dcv9 down");
  sh(kIp + " link set dcv9 mtu 72");  // CANFD_MTU: the interface carries FD frames
  sh(kIp + " link set dcv9 up");
  SocketCanOptions o;
  o.interface = "dcv9";
  o.receive_ids = {kIds.setpoint};
  o.fd = true;
  auto rx = SocketCanPort::open(o);
  ASSERT_TRUE(rx.has_value()) << rx.error().message;
  CanSinkConfig c = sink_config("dcv9");
  c.fd = true;
  CanSink sink(c);
  auto started = sink.start();
  ASSERT_TRUE(started.has_value());
  ASSERT_FALSE(started->has_value()) << **started;
  Setpoint s = setpoint(77);
  s.trigger_sequence = 123456789;
  s.track_id = 4321;
  sink.offer(s);
  const auto frames = collect(**rx, kIds.setpoint, 1);
  ASSERT_EQ(frames.size(), 1U);
  EXPECT_TRUE(frames[0].frame.fd);
  EXPECT_EQ(frames[0].frame.len, 16);
  const auto f = decode_setpoint(frames[0].frame, kIds.setpoint);
  ASSERT_TRUE(f.has_value()) << describe(f.error());
  EXPECT_TRUE(f->extended);
  EXPECT_EQ(f->trigger_sequence, 123456789U);
  EXPECT_EQ(f->track_id, 4321);
  EXPECT_EQ(f->sequence, 77);
  EXPECT_NEAR(f->x_mm, s.x_m * 1e3, 0.05 + 1e-9);
  sink.stop();

  // A classic-only interface refuses an FD sink at start with a message saying why.
  make_vcan("dcv10");
  sh(kIp + " link set dcv10 down");
  sh(kIp + " link set dcv10 mtu 16");  // CAN_MTU: classic frames only (vcan's default is FD)
  sh(kIp + " link set dcv10 up");
  c.interface = "dcv10";
  CanSink classic(c);
  auto refused = classic.start();
  ASSERT_TRUE(refused.has_value());
  ASSERT_TRUE(refused->has_value());
  EXPECT_NE((*refused)->find("does not carry CAN FD"), std::string::npos) << **refused;
  classic.stop();
}

TEST(VmCan, CandumpShowsTheSetpointsAndTheDbcDecodesACapturedFrame) {
  make_vcan("dcv2");
  auto rx = listener("dcv2", {kIds.setpoint});
  ASSERT_TRUE(rx);
  // busybox's timeout ends candump whatever happens here, so a failing test cannot leave it
  // running (it would hold the console pipe open and hang the VM's test script).
  std::FILE* dump = ::popen("exec timeout 30 /usr/bin/candump -L -n 3 dcv2,120:7FF 2>&1", "r");
  ASSERT_NE(dump, nullptr);
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // candump binds
  CanSink sink(sink_config("dcv2"));
  ASSERT_TRUE(sink.start().has_value());
  std::vector<Received> sent;
  for (std::uint32_t i = 0; i < 3; ++i) {
    sink.offer(setpoint(100 + i * 37));
    const auto got = collect(*rx, kIds.setpoint, 1);  // one at a time: none replaces another
    sent.insert(sent.end(), got.begin(), got.end());
  }
  std::vector<std::string> lines;
  char buffer[256];
  while (lines.size() < 3 && std::fgets(buffer, sizeof buffer, dump) != nullptr) lines.emplace_back(buffer);
  ::pclose(dump);
  sink.stop();
  ASSERT_EQ(sent.size(), 3U);
  ASSERT_EQ(lines.size(), 3U) << "candump printed fewer frames than were sent";

  const dbc::Database db = dbc::read(dbc_path());
  ASSERT_TRUE(db.error.empty()) << db.error;
  const dbc::Message* m = db.by_name("Setpoint");
  ASSERT_NE(m, nullptr);
  for (std::size_t i = 0; i < lines.size(); ++i) {
    std::printf("candump: %s", lines[i].c_str());
    const auto logged = dbc::parse_candump_line(lines[i]);
    ASSERT_TRUE(logged.has_value()) << lines[i];
    EXPECT_EQ(logged->id, m->id);
    ASSERT_EQ(logged->data.size(), 8U);
    EXPECT_EQ(0, std::memcmp(logged->data.data(), sent[i].frame.data.data(), 8)) << "candump shows another frame";
    const auto decoded = decode_setpoint(sent[i].frame, kIds.setpoint).value();
    const auto v = [&](const char* n) { return dbc::decode(*m->signal(n), logged->data.data(), 8).value(); };
    EXPECT_NEAR(v("X"), decoded.x_mm, 1e-9);
    EXPECT_NEAR(v("Y"), decoded.y_mm, 1e-9);
    EXPECT_NEAR(v("TimeToImpact"), decoded.time_to_impact_ms, 1e-9);
    EXPECT_NEAR(v("Sigma"), decoded.sigma_mm, 1e-9);
    EXPECT_EQ(v("TrackId"), decoded.track);
    EXPECT_EQ(v("AliveCounter"), decoded.counter);
    std::printf("  DBC: X %.1f mm, Y %.1f mm, TimeToImpact %.2f ms, Sigma %.1f mm, TrackId %.0f, AliveCounter %.0f\n",
                v("X"), v("Y"), v("TimeToImpact"), v("Sigma"), v("TrackId"), v("AliveCounter"));
  }
}

TEST(VmCan, FullTxQueueNeverBlocksTheSenderAndKeepsTheNewestSetpoint) {
  make_vcan("dcv3");
  // A slow qdisc with room for about two frames: a flood fills it and sends fail with ENOBUFS.
  sh(kTc + " qdisc add dev dcv3 root tbf rate 8kbit burst 64 limit 48");
  auto rx = listener("dcv3", {kIds.setpoint});
  ASSERT_TRUE(rx);
  CanSink sink(sink_config("dcv3"));
  ASSERT_TRUE(sink.start().has_value());
  constexpr std::uint32_t kCount = 3000;
  std::int64_t slowest = 0;
  for (std::uint32_t i = 0; i < kCount; ++i) {
    const Setpoint s = setpoint(i, 5'000'000'000);
    const std::int64_t t0 = monotonic_now_ns();
    sink.offer(s);
    slowest = std::max(slowest, monotonic_now_ns() - t0);
  }
  std::printf("offer() x %u into a full queue: slowest call %.1f us (TCG; not asserted)\n", kCount, 1e-3 * static_cast<double>(slowest));
  EXPECT_GT(sink.stats().queue_full, 0U) << "the queue never filled: the test did not test anything";
  const auto frames = collect(*rx, kIds.setpoint, kCount, 3000);
  ASSERT_FALSE(frames.empty());
  const auto last = decode_setpoint(frames.back().frame, kIds.setpoint);
  ASSERT_TRUE(last.has_value());
  EXPECT_NEAR(last->x_mm, setpoint(kCount - 1).x_m * 1e3, 0.05 + 1e-9) << "the last frame on the bus is not the newest setpoint";
  const auto c = sink.counters();
  const auto st = sink.stats();
  EXPECT_EQ(c.offered, kCount);
  EXPECT_EQ(st.sent + c.replaced + c.failed, kCount) << "a setpoint was neither sent, replaced nor counted failed";
  EXPECT_EQ(frames.size(), st.sent);
  EXPECT_LT(st.sent, kCount / 2) << "frames queued behind each other instead of being replaced";
  std::system((kTc + " -s qdisc show dev dcv3").c_str());
  std::printf("sent %llu, replaced %llu, queue full %llu times\n", static_cast<unsigned long long>(st.sent),
              static_cast<unsigned long long>(c.replaced), static_cast<unsigned long long>(st.queue_full));
  sink.stop();
}

TEST(VmCan, LinkDownIsReportedAndTheSinkRecoversWhenItComesBack) {
  make_vcan("dcv4");
  auto rx = listener("dcv4", {kIds.setpoint, kIds.heartbeat});
  ASSERT_TRUE(rx);
  CanSink sink(sink_config("dcv4"));
  ASSERT_TRUE(sink.start().has_value());
  sink.offer(setpoint(1));
  ASSERT_EQ(collect(*rx, kIds.setpoint, 1).size(), 1U);

  sh(kIp + " link set dcv4 down");
  for (std::uint32_t i = 0; i < 5; ++i) sink.offer(setpoint(2 + i));
  EXPECT_GE(sink.counters().failed, 5U);
  EXPECT_TRUE(eventually([&] { return (sink.stats().faults & fault::kLinkDown) != 0; }));

  sh(kIp + " link set dcv4 up");
  std::vector<Received> got;
  ASSERT_TRUE(eventually([&] {
    sink.offer(setpoint(10));
    got = collect(*rx, kIds.setpoint, 1, 50);
    return !got.empty();
  })) << "no setpoint after the link came back";
  EXPECT_TRUE(eventually([&] { return (sink.stats().faults & fault::kLinkDown) == 0; }));
  sink.stop();
}

TEST(VmCan, VanishedInterfaceIsReopenedWhenItReturns) {
  make_vcan("dcv5");
  CanSink sink(sink_config("dcv5"));
  ASSERT_TRUE(sink.start().has_value());
  sh(kIp + " link del dev dcv5");
  ASSERT_TRUE(eventually([&] {
    sink.offer(setpoint(1));
    return !sink.stats().connected;
  })) << "the sink did not notice the interface went away";
  make_vcan("dcv5");
  ASSERT_TRUE(eventually([&] { return sink.stats().connected; }));
  EXPECT_GE(sink.stats().reopened, 1U);
  auto rx = listener("dcv5", {kIds.setpoint});
  ASSERT_TRUE(rx);
  std::vector<Received> got;
  ASSERT_TRUE(eventually([&] {
    sink.offer(setpoint(2));
    got = collect(*rx, kIds.setpoint, 1, 50);
    return !got.empty();
  }));
  sink.stop();
}

TEST(VmCan, MissingThenDownInterfaceAtStartIsReportedAndRetried) {
  std::system((kIp + " link del dev dcv6 2>/dev/null").c_str());
  CanSink sink(sink_config("dcv6"));
  auto started = sink.start();
  ASSERT_TRUE(started.has_value());
  ASSERT_TRUE(started->has_value());
  EXPECT_NE((*started)->find("'dcv6' does not exist"), std::string::npos) << **started;
  sink.offer(setpoint(0));
  EXPECT_EQ(sink.counters().failed, 1U);
  sh(kIp + " link add dev dcv6 type vcan");
  EXPECT_TRUE(eventually([&] { return sink.last_problem().find("is down") != std::string::npos; })) << sink.last_problem();
  EXPECT_FALSE(sink.stats().connected);
  sh(kIp + " link set dcv6 up");
  ASSERT_TRUE(eventually([&] { return sink.stats().connected; }));
  auto rx = listener("dcv6", {kIds.setpoint});
  ASSERT_TRUE(rx);
  sink.offer(setpoint(1));
  EXPECT_EQ(collect(*rx, kIds.setpoint, 1).size(), 1U);
  sink.stop();
}

void inject_error_frame(const std::string& interface, canid_t error_class) {
  const int s = ::socket(PF_CAN, SOCK_RAW, CAN_RAW);
  ASSERT_GE(s, 0);
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = static_cast<int>(if_nametoindex(interface.c_str()));
  ASSERT_EQ(::bind(s, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  can_frame f{};
  f.can_id = CAN_ERR_FLAG | error_class;
  f.len = CAN_ERR_DLC;
  ASSERT_EQ(::write(s, &f, sizeof f), static_cast<ssize_t>(sizeof f)) << std::strerror(errno);
  ::close(s);
}

TEST(VmCan, BusOffErrorFrameIsDetectedReportedAndClearedOnRestart) {
  make_vcan("dcv7");
  auto rx = listener("dcv7", {kIds.heartbeat});
  ASSERT_TRUE(rx);
  CanSink sink(sink_config("dcv7"));
  ASSERT_TRUE(sink.start().has_value());
  inject_error_frame("dcv7", CAN_ERR_BUSOFF);
  ASSERT_TRUE(eventually([&] { return sink.stats().bus_off_events == 1; }));
  ASSERT_TRUE(eventually([&] { return (sink.stats().faults & fault::kBusOff) != 0; }));
  bool fault_heartbeat = false;
  ASSERT_TRUE(eventually([&] {
    for (const Received& r : collect(*rx, kIds.heartbeat, 100, 30)) {
      const auto h = decode_heartbeat(r.frame, kIds.heartbeat);
      if (h && h->state == TrackerState::fault && (h->faults & fault::kBusOff) != 0) fault_heartbeat = true;
    }
    return fault_heartbeat;
  })) << "no heartbeat reported the bus-off";
  inject_error_frame("dcv7", CAN_ERR_RESTARTED);
  ASSERT_TRUE(eventually([&] { return sink.stats().restarts == 1; }));
  EXPECT_TRUE(eventually([&] { return (sink.stats().faults & fault::kBusOff) == 0; }));
  EXPECT_GE(sink.stats().error_frames, 2U);
  sink.stop();
}

TEST(VmCan, RobotStatusFramesArriveThroughTheFilterOthersDoNot) {
  make_vcan("dcv8");
  CanSink sink(sink_config("dcv8"));
  ASSERT_TRUE(sink.start().has_value());
  auto tx = listener("dcv8", {});
  ASSERT_TRUE(tx);
  RobotStatusFields r;
  r.state = RobotState::moving;
  r.board_x_mm = -33.3;
  r.board_y_mm = 44.4;
  r.throws = 9;
  r.catches = 7;
  for (std::uint8_t i = 0; i < 3; ++i) {
    r.counter = i;
    r.setpoint_counter = static_cast<std::uint8_t>(10 + i);
    ASSERT_EQ(tx->send(encode_robot_status(r, kIds.robot_status)).status, SendStatus::sent);
  }
  // Others on the bus: not for the appliance, so the filter keeps them out.
  CanFrame other = encode_robot_status(r, kIds.robot_status);
  for (const std::uint32_t id : {0x141U, 0x7FFU, kIds.setpoint, 0x000U}) {
    other.id = id;
    ASSERT_EQ(tx->send(other).status, SendStatus::sent);
  }
  CanFrame corrupt = encode_robot_status(r, kIds.robot_status);
  corrupt.data[4] ^= 0x01;
  ASSERT_EQ(tx->send(corrupt).status, SendStatus::sent);
  CanFrame short_frame = encode_robot_status(r, kIds.robot_status);
  short_frame.len = 7;
  ASSERT_EQ(tx->send(short_frame).status, SendStatus::sent);

  ASSERT_TRUE(eventually([&] { return sink.stats().robot_status_received == 3 && sink.stats().robot_status_rejected == 2; }))
      << sink.stats().robot_status_received << " received, " << sink.stats().robot_status_rejected << " rejected";
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  EXPECT_EQ(sink.stats().robot_status_received, 3U);
  EXPECT_EQ(sink.stats().robot_status_rejected, 2U);
  EXPECT_EQ(sink.stats().robot_counter_skips, 0U);
  const RobotStatusSnapshot s = sink.robot_status();
  ASSERT_TRUE(s.valid);
  EXPECT_EQ(s.fields.state, RobotState::moving);
  EXPECT_NEAR(s.fields.board_x_mm, -33.3, 0.05);
  EXPECT_EQ(s.fields.setpoint_counter, 12);
  EXPECT_EQ(s.fields.catches, 7);
  EXPECT_NE(sink.last_problem().find("robot status rejected"), std::string::npos) << sink.last_problem();
  sink.stop();
}

}  // namespace
