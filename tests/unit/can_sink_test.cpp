// CanSink over a scripted port (no kernel CAN needed): setpoints go out encoded; a full queue
// holds only the newest setpoint and sends it once the queue has room; a down link counts
// failures and recovers; a missing interface at start is reported and retried; robot status
// frames are decoded or rejected with a reason; offer() does not allocate.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <mutex>
#include <thread>

#include "allocation_counter.hpp"
#include "dartcatch/drivers/can/can_sink.hpp"
#include "dartcatch/drivers/can/socketcan.hpp"
#include "transmit_recorder.hpp"

namespace {

using namespace dartcatch::can;
using dartcatch::setpoint::Setpoint;

// Shared between the test and the sink's service thread.
struct Bus {
  std::mutex mutex;
  SendStatus answer = SendStatus::sent;  // what the next sends return
  std::vector<CanFrame> sent;
  std::deque<Received> to_receive;
  int opens_to_fail = 0;
  int opens = 0;
  int send_calls = 0;
  bool stamp_sends = false;      // the port gives a software transmit stamp for every frame sent
  std::deque<TxStamp> stamps;
  std::vector<CanFrame> sent_with(std::uint32_t id) {
    std::lock_guard lock(mutex);
    std::vector<CanFrame> out;
    for (const CanFrame& f : sent) {
      if (f.id == id) out.push_back(f);
    }
    return out;
  }
};

class ScriptedPort final : public CanPort {
 public:
  explicit ScriptedPort(Bus& bus) : bus_(bus) {}
  SendResult send(const CanFrame& frame) noexcept override {
    std::lock_guard lock(bus_.mutex);
    ++bus_.send_calls;
    if (bus_.answer != SendStatus::sent) return {bus_.answer, 0};
    bus_.sent.push_back(frame);
    if (bus_.stamp_sends) bus_.stamps.push_back(TxStamp{frame, monotonic_now_ns(), 0});
    return {SendStatus::sent, 0};
  }
  std::optional<Received> receive(ReceiveStatus* why) noexcept override {
    if (why != nullptr) *why = ReceiveStatus::empty;
    std::lock_guard lock(bus_.mutex);
    if (bus_.to_receive.empty()) return std::nullopt;
    Received r = bus_.to_receive.front();
    bus_.to_receive.pop_front();
    return r;
  }
  std::optional<TxStamp> tx_stamp() noexcept override {
    std::lock_guard lock(bus_.mutex);
    if (bus_.stamps.empty()) return std::nullopt;
    TxStamp t = bus_.stamps.front();
    bus_.stamps.pop_front();
    return t;
  }
  void wait(std::int64_t timeout_ns) noexcept override {
    std::this_thread::sleep_for(std::chrono::nanoseconds(std::min<std::int64_t>(timeout_ns, 1'000'000)));
  }

 private:
  Bus& bus_;
};

CanPortOpener opener_for(Bus& bus) {
  return [&bus]() -> dartcatch::Result<std::unique_ptr<CanPort>> {
    std::lock_guard lock(bus.mutex);
    ++bus.opens;
    if (bus.opens_to_fail > 0) {
      --bus.opens_to_fail;
      return dartcatch::fail("CAN interface 'vcan9' does not exist");
    }
    return std::unique_ptr<CanPort>(new ScriptedPort(bus));
  };
}

CanSinkConfig fast_config() {
  CanSinkConfig c;
  c.interface = "vcan9";
  c.heartbeat_period_ns = 5'000'000;
  c.reopen_period_ns = 5'000'000;
  c.resend_period_ns = 500'000;
  return c;
}

Setpoint setpoint(std::uint32_t sequence, double x_m) {
  Setpoint s;
  s.sequence = sequence;
  s.track_id = 3;
  s.x_m = x_m;
  s.y_m = -0.02;
  s.made_ns = monotonic_now_ns();
  s.trigger_ns = s.made_ns - 5'000'000;
  s.t_impact_ns = s.made_ns + 300'000'000;
  s.cov_xx = s.cov_yy = 1e-6;
  return s;
}

template <class Predicate>
bool eventually(Predicate p) {
  for (int i = 0; i < 2000; ++i) {
    if (p()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return p();
}

TEST(CanSink, SendsEncodedSetpointsWithCountingAliveCounter) {
  Bus bus;
  CanSink sink(fast_config(), opener_for(bus));
  auto started = sink.start();
  ASSERT_TRUE(started.has_value());
  EXPECT_FALSE(started->has_value()) << **started;
  std::vector<Setpoint> offered;
  for (std::uint32_t i = 0; i < 20; ++i) {
    offered.push_back(setpoint(i, 0.001 * i));
    sink.offer(offered.back());
  }
  // The last one may still be on its way from the service thread.
  ASSERT_TRUE(eventually([&] { return bus.sent_with(0x120).size() + sink.counters().replaced == 20; }));
  const std::int64_t checked_ns = monotonic_now_ns();
  // One frame per offer, except when the service thread held the send flag at that moment: then
  // the next offer replaced the waiting setpoint (newest wins), and the counters say so.
  const auto frames = bus.sent_with(0x120);
  ASSERT_FALSE(frames.empty());
  const auto c = sink.counters();
  EXPECT_EQ(c.offered, 20U);
  EXPECT_EQ(frames.size() + c.replaced, 20U);
  EXPECT_EQ(c.failed, 0U);
  double last_x = -1.0;
  for (std::size_t k = 0; k < frames.size(); ++k) {
    const auto f = decode_setpoint(frames[k], 0x120);
    ASSERT_TRUE(f.has_value()) << describe(f.error());
    EXPECT_GT(f->x_mm, last_x) << "frames out of offer order";
    EXPECT_NEAR(f->x_mm, std::round(f->x_mm), 0.05) << "not an offered setpoint";  // offered x: whole mm
    last_x = f->x_mm;
    EXPECT_EQ(f->counter, k % 16);
    EXPECT_EQ(f->track, 3);
    // Counted from the send: between the offer and now.
    const Setpoint& s = offered[static_cast<std::size_t>(std::lround(f->x_mm))];
    EXPECT_LE(f->time_to_impact_ms, 1e-6 * static_cast<double>(s.t_impact_ns - s.made_ns) + 0.125);
    EXPECT_GE(f->time_to_impact_ms, 1e-6 * static_cast<double>(s.t_impact_ns - checked_ns) - 0.125);
    EXPECT_NEAR(f->sigma_mm, 1.0, 0.25);
  }
  EXPECT_NEAR(last_x, 19.0, 0.05) << "the newest setpoint did not go out";
  EXPECT_TRUE(eventually([&] { return !bus.sent_with(0x121).empty(); })) << "no heartbeat";
  sink.stop();
}

TEST(CanSink, FullQueueHoldsOnlyTheNewestAndSendsItWhenThereIsRoom) {
  Bus bus;
  CanSink sink(fast_config(), opener_for(bus));
  ASSERT_TRUE(sink.start().has_value());
  {
    std::lock_guard lock(bus.mutex);
    bus.answer = SendStatus::queue_full;
  }
  for (std::uint32_t i = 0; i < 50; ++i) sink.offer(setpoint(i, 0.002 * i));
  EXPECT_TRUE(bus.sent_with(0x120).empty());
  EXPECT_GE(sink.stats().queue_full, 1U);
  {
    std::lock_guard lock(bus.mutex);
    bus.answer = SendStatus::sent;
  }
  ASSERT_TRUE(eventually([&] {
    const auto sent = bus.sent_with(0x120);
    return !sent.empty() && std::fabs(decode_setpoint(sent.back(), 0x120).value().x_mm - 98.0) < 0.05;
  })) << "the newest setpoint (49) never left";
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  const auto frames = bus.sent_with(0x120);
  // Only the newest leaves — plus, at most, the one a sender had in its hands (taken, not yet
  // handed to the port) when the queue got room: that one was in flight, not waiting.
  ASSERT_LE(frames.size(), 2U);
  const auto f = decode_setpoint(frames.back(), 0x120);
  ASSERT_TRUE(f.has_value());
  EXPECT_NEAR(f->x_mm, 98.0, 0.05);  // setpoint 49
  const auto c = sink.counters();
  EXPECT_EQ(c.offered, 50U);
  EXPECT_EQ(c.replaced + frames.size(), 50U);
  EXPECT_EQ(c.failed, 0U);
  sink.stop();
}

TEST(CanSink, LinkDownCountsFailuresRaisesTheFaultAndRecovers) {
  Bus bus;
  CanSink sink(fast_config(), opener_for(bus));
  ASSERT_TRUE(sink.start().has_value());
  {
    std::lock_guard lock(bus.mutex);
    bus.answer = SendStatus::link_down;
  }
  for (std::uint32_t i = 0; i < 5; ++i) sink.offer(setpoint(i, 0.0));
  // Each refused (failed) or, if the service thread held the send flag, replaced by the next.
  EXPECT_TRUE(eventually([&] { return sink.counters().failed + sink.counters().replaced == 5; }));
  EXPECT_GE(sink.counters().failed, 1U);
  EXPECT_TRUE(eventually([&] { return (sink.stats().faults & fault::kLinkDown) != 0; }));
  {
    std::lock_guard lock(bus.mutex);
    bus.answer = SendStatus::sent;
  }
  sink.offer(setpoint(5, 0.05));
  ASSERT_TRUE(eventually([&] { return bus.sent_with(0x120).size() == 1; }));
  EXPECT_TRUE(eventually([&] { return (sink.stats().faults & fault::kLinkDown) == 0; }));
  // The heartbeat told the robot: at least one says fault, a later one does not.
  bool saw_fault = false, saw_recovered = false;
  for (const CanFrame& f : bus.sent_with(0x121)) {
    const auto h = decode_heartbeat(f, 0x121);
    ASSERT_TRUE(h.has_value());
    if (h->state == TrackerState::fault) saw_fault = true;
    if (saw_fault && h->state != TrackerState::fault) saw_recovered = true;
  }
  EXPECT_TRUE(eventually([&] {
    for (const CanFrame& f : bus.sent_with(0x121)) {
      const auto h = decode_heartbeat(f, 0x121);
      if (h && h->state != TrackerState::fault && (h->faults & fault::kLinkDown) == 0) saw_recovered = true;
    }
    return saw_recovered;
  }));
  sink.stop();
}

TEST(CanSink, MissingInterfaceAtStartIsReportedAndRetried) {
  Bus bus;
  bus.opens_to_fail = 3;
  CanSinkConfig config = fast_config();
  config.reopen_period_ns = 50'000'000;  // the first offer surely finds no channel
  CanSink sink(config, opener_for(bus));
  auto started = sink.start();
  ASSERT_TRUE(started.has_value());
  ASSERT_TRUE(started->has_value());
  EXPECT_NE((*started)->find("vcan9"), std::string::npos);
  sink.offer(setpoint(0, 0.0));  // nowhere to go: counted (by whichever thread sends), never blocks
  EXPECT_TRUE(eventually([&] { return sink.counters().failed == 1; }));
  ASSERT_TRUE(eventually([&] { return sink.stats().connected; }));
  EXPECT_GE(sink.stats().open_failures, 3U);
  EXPECT_GE(sink.stats().reopened, 1U);
  sink.offer(setpoint(1, 0.01));
  EXPECT_TRUE(eventually([&] { return bus.sent_with(0x120).size() == 1; }));
  sink.stop();
}

TEST(CanSink, InterfaceThatDisappearsIsReopened) {
  Bus bus;
  CanSink sink(fast_config(), opener_for(bus));
  ASSERT_TRUE(sink.start().has_value());
  {
    std::lock_guard lock(bus.mutex);
    bus.answer = SendStatus::no_device;
  }
  sink.offer(setpoint(0, 0.0));
  EXPECT_TRUE(eventually([&] { return sink.counters().failed == 1; }));
  {
    std::lock_guard lock(bus.mutex);
    bus.answer = SendStatus::sent;
  }
  ASSERT_TRUE(eventually([&] {
    std::lock_guard lock(bus.mutex);
    return bus.opens >= 2;
  }));
  ASSERT_TRUE(eventually([&] { return sink.stats().connected; }));
  sink.offer(setpoint(1, 0.01));
  EXPECT_TRUE(eventually([&] { return bus.sent_with(0x120).size() == 1; }));
  sink.stop();
}

TEST(CanSink, RobotStatusIsDecodedOrRejectedWithAReason) {
  Bus bus;
  CanSink sink(fast_config(), opener_for(bus));
  RobotStatusFields r;
  r.state = RobotState::holding;
  r.board_x_mm = 12.5;
  r.throws = 4;
  r.catches = 3;
  Received good;
  good.frame = encode_robot_status(r, 0x140);
  good.rx_ns = monotonic_now_ns();
  Received bad = good;
  bad.frame.data[3] ^= 0x10;
  Received bus_off;
  bus_off.is_error = true;
  bus_off.event.bus_off = true;
  {
    std::lock_guard lock(bus.mutex);
    bus.to_receive = {bad, good, bus_off};
  }
  ASSERT_TRUE(sink.start().has_value());
  ASSERT_TRUE(eventually([&] { return sink.stats().robot_status_received == 1 && sink.stats().bus_off_events == 1; }));
  EXPECT_EQ(sink.stats().robot_status_rejected, 1U);
  const RobotStatusSnapshot s = sink.robot_status();
  ASSERT_TRUE(s.valid);
  EXPECT_EQ(s.fields.state, RobotState::holding);
  EXPECT_NEAR(s.fields.board_x_mm, 12.5, 0.05);
  EXPECT_EQ(s.fields.catches, 3);
  EXPECT_TRUE(eventually([&] { return (sink.stats().faults & fault::kBusOff) != 0; }));
  sink.stop();
}

TEST(CanSink, OfferDoesNotAllocate) {
  Bus bus;
  CanSink sink(fast_config(), opener_for(bus));
  ASSERT_TRUE(sink.start().has_value());
  {
    std::lock_guard lock(bus.mutex);
    bus.sent.reserve(4096);
  }
  sink.offer(setpoint(0, 0.0));
  std::vector<Setpoint> prepared;
  for (std::uint32_t i = 0; i < 1000; ++i) prepared.push_back(setpoint(i, 0.0));
  const long before = dartcatch::test::allocation_count();
  for (const Setpoint& s : prepared) sink.offer(s);
  EXPECT_EQ(dartcatch::test::allocation_count() - before, 0);
  sink.stop();
}

// What the pipeline's TransmitListener gets: every matched stamp of a setpoint frame, on the
// service thread, with the setpoint's trigger sequence, trigger time and hand-over time; and
// the counts. Detached, it is called no more.
TEST(CanSink, ReportsEachMatchedTransmitStampWithItsTriggerSequence) {
  Bus bus;
  bus.stamp_sends = true;
  CanSink sink(fast_config(), opener_for(bus));
  dartcatch::test::TransmitRecorder listener;
  EXPECT_TRUE(sink.set_transmit_listener(&listener));
  ASSERT_TRUE(sink.start().has_value());
  std::vector<Setpoint> offered;
  for (std::uint32_t i = 0; i < 10; ++i) {
    Setpoint s = setpoint(i, 0.001 * i);
    s.trigger_sequence = 100 + 3 * i;
    offered.push_back(s);
    sink.offer(s);
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  ASSERT_TRUE(eventually([&] { return bus.sent_with(0x120).size() + sink.counters().replaced == 10; }));
  const std::size_t frames = bus.sent_with(0x120).size();
  ASSERT_TRUE(eventually([&] { return sink.stats().tx_stamps == frames; }));
  ASSERT_TRUE(eventually([&] {
    std::lock_guard lock(listener.mutex);
    return listener.counts.stamped == frames;
  }));
  sink.stop();
  std::lock_guard lock(listener.mutex);
  ASSERT_EQ(listener.stamps.size(), frames);
  std::int64_t previous_sequence = -1;
  for (const auto& st : listener.stamps) {
    const auto it = std::find_if(offered.begin(), offered.end(), [&](const Setpoint& s) { return s.trigger_sequence == st.trigger_sequence; });
    ASSERT_NE(it, offered.end()) << st.trigger_sequence;
    EXPECT_EQ(st.trigger_ns, it->trigger_ns);
    EXPECT_EQ(st.handed_ns, it->made_ns);
    EXPECT_EQ(st.setpoint_sequence, it->sequence);
    EXPECT_GE(st.transmit_ns, st.handed_ns);
    EXPECT_FALSE(st.hardware_stamp);
    EXPECT_GT(st.trigger_sequence, previous_sequence);  // in the order sent: trigger order
    previous_sequence = st.trigger_sequence;
  }
  EXPECT_EQ(listener.counts.sent, sink.stats().sent);
  EXPECT_EQ(listener.counts.unmatched, 0u);
  EXPECT_EQ(sink.trigger_to_tx_ns().size(), frames);  // the run summary's samples: the same stamps

  // Detached: no more calls (the pipeline detaches before its segment goes).
  EXPECT_TRUE(sink.set_transmit_listener(nullptr));
}

TEST(CanSink, DetachedListenerIsNotCalled) {
  Bus bus;
  bus.stamp_sends = true;
  CanSink sink(fast_config(), opener_for(bus));
  dartcatch::test::TransmitRecorder listener;
  sink.set_transmit_listener(&listener);
  sink.set_transmit_listener(nullptr);
  ASSERT_TRUE(sink.start().has_value());
  sink.offer(setpoint(1, 0.0));
  ASSERT_TRUE(eventually([&] { return sink.stats().tx_stamps == 1; }));
  sink.stop();
  std::lock_guard lock(listener.mutex);
  EXPECT_TRUE(listener.stamps.empty());
  EXPECT_EQ(listener.count_calls, 0);
}

}  // namespace
