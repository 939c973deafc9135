// Across processes (fork; the child attaches by name): frames both ways, zero copy at the same
// segment offset, and a reader killed with SIGKILL gets its slot references reclaimed.
#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <optional>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

#include "dartcatch/shm/publisher.hpp"
#include "dartcatch/shm/subscriber.hpp"
#include "shm_test_names.hpp"

namespace dartcatch::shm {
namespace {

constexpr std::uint64_t kFramesEachWay = 2000;

SegmentConfig config() {
  SegmentConfig c;
  c.slot_count = 4;
  c.max_frame_bytes = 8192;
  c.max_readers = 2;
  c.reader_ring_capacity = 4;
  return c;
}

// What the writer puts in the payload: its own segment offset, so the reader can compare.
struct Stamp {
  std::uint64_t sequence;
  std::uint64_t written_at_offset;
};

bool wait_until(auto&& condition) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (!condition()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::yield();
  }
  return true;
}

std::optional<Sample> take_within_deadline(Subscriber& s) {
  std::optional<Sample> got;
  wait_until([&] {
    auto r = s.take();
    if (r) got.emplace(std::move(*r));
    return got.has_value() || (!r && r.error() != ShmError::ring_empty);
  });
  return got;
}

bool publish(Publisher& p, std::uint64_t seq) {
  std::optional<Loan> loan;
  if (!wait_until([&] {
        auto l = p.loan();
        if (l) loan.emplace(std::move(*l));
        return loan.has_value();
      }))
    return false;
  loan->header().trigger_sequence = seq;
  Stamp* stamp = loan->payload_as<Stamp>();
  stamp->sequence = seq;
  stamp->written_at_offset = p.region().offset_of(stamp);
  p.publish(std::move(*loan));
  return true;
}

// Child: echo every frame of `down` back on `up` as sequence + 1'000'000. Returns the exit code
// (0 = fine) so that its own objects are destroyed (and its segment unlinked) before _exit.
int echo_child(const std::string& down, const std::string& up) {
  auto back = Publisher::create(up, config());
  if (!back) return 10;
  std::optional<Subscriber> in;
  if (!wait_until([&] {
        auto s = Subscriber::attach(down);
        if (s) in.emplace(std::move(*s));
        return in.has_value();
      }))
    return 11;
  if (!wait_until([&] { return back->active_readers() == 1; })) return 12;
  for (std::uint64_t i = 0; i < kFramesEachWay; ++i) {
    auto sample = take_within_deadline(*in);
    if (!sample) return 13;
    const Stamp* s = sample->payload_as<Stamp>();
    if (s->sequence != i || sample->header().trigger_sequence != i) return 14;
    if (s->written_at_offset != sample->payload_offset()) return 15;  // not the producer's bytes
    (void)sample->release();
    if (!publish(*back, i + 1'000'000)) return 16;
  }
  // Stay until the parent has read the last frame (the publisher's exit would retire the segment).
  if (!wait_until([&] { return back->free_slots() == config().slot_count; })) return 17;
  return 0;
}

TEST(ShmProcess, FramesTravelBothWaysZeroCopy) {
  const auto down = test::unique_shm_name("down");
  const auto up = test::unique_shm_name("up");
  auto publisher = Publisher::create(down, config());
  ASSERT_TRUE(publisher.has_value()) << publisher.error().message;
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) _exit(echo_child(down, up));

  std::optional<Subscriber> back;
  ASSERT_TRUE(wait_until([&] {
    auto s = Subscriber::attach(up);
    if (s) back.emplace(std::move(*s));
    return back.has_value();
  }));
  ASSERT_TRUE(wait_until([&] { return publisher->active_readers() == 1; }));
  std::uint64_t wrong = 0;
  for (std::uint64_t i = 0; i < kFramesEachWay; ++i) {
    ASSERT_TRUE(publish(*publisher, i));
    auto reply = take_within_deadline(*back);
    ASSERT_TRUE(reply.has_value()) << "frame " << i;
    const Stamp* s = reply->payload_as<Stamp>();
    if (s->sequence != i + 1'000'000 || s->written_at_offset != reply->payload_offset()) ++wrong;
  }
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
  EXPECT_EQ(wrong, 0u);
  EXPECT_EQ(publisher->counters().published.load(), kFramesEachWay);
}

TEST(ShmProcess, KilledReaderSlotsAreReclaimed) {
  const auto name = test::unique_shm_name();
  auto publisher = Publisher::create(name, config());
  ASSERT_TRUE(publisher.has_value());
  int ready[2];
  ASSERT_EQ(pipe(ready), 0);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    auto reader = Subscriber::attach(name);
    if (!reader) _exit(20);
    std::optional<Sample> held[3];
    char c = 'a';
    if (write(ready[1], &c, 1) != 1) _exit(21);
    for (auto& h : held) {
      h = take_within_deadline(*reader);  // holds three slots and never lets go
      if (!h) _exit(22);
    }
    c = 'b';
    if (write(ready[1], &c, 1) != 1) _exit(23);
    for (;;) pause();
  }
  char c = 0;
  ASSERT_EQ(read(ready[0], &c, 1), 1);
  for (std::uint64_t i = 0; i < 3; ++i) ASSERT_TRUE(publish(*publisher, i));
  ASSERT_EQ(read(ready[0], &c, 1), 1);
  ASSERT_EQ(c, 'b');
  ASSERT_TRUE(publish(*publisher, 3));  // queued in the child's ring, never taken
  EXPECT_EQ(publisher->free_slots(), 0u);
  EXPECT_FALSE(publisher->loan().has_value());  // exhausted, and the producer did not block
  EXPECT_EQ(publisher->reclaim_readers(), 0u);  // alive: nothing to reclaim

  ASSERT_EQ(kill(child, SIGKILL), 0);
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);  // a zombie still counts as alive
  ASSERT_TRUE(WIFSIGNALED(status));
  EXPECT_EQ(publisher->reclaim_readers(), 1u);
  EXPECT_EQ(publisher->free_slots(), config().slot_count);
  EXPECT_EQ(publisher->counters().reclaimed_slot_refs.load(), 4u);
  EXPECT_EQ(publisher->counters().pool_exhausted_drops.load(), 1u);
  EXPECT_EQ(publisher->active_readers(), 0u);
  EXPECT_TRUE(publisher->loan().has_value());
  close(ready[0]);
  close(ready[1]);
}

}  // namespace
}  // namespace dartcatch::shm
