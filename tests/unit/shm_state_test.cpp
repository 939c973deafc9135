// Single-thread semantics of the seqlock latest-state block and the overwrite-oldest telemetry ring.
#include <gtest/gtest.h>

#include <new>

#include "dartcatch/shm/latest_state.hpp"
#include "dartcatch/shm/seqlock.hpp"
#include "dartcatch/shm/telemetry_ring.hpp"

namespace dartcatch::shm {
namespace {

TEST(ShmSeqlock, EmptyUntilFirstWrite) {
  SeqlockBlock<LatestState> block;
  EXPECT_FALSE(block.try_read().has_value());
  EXPECT_EQ(block.version(), 0u);
}

TEST(ShmSeqlock, ReadsBackTheLastWrite) {
  SeqlockBlock<LatestState> block;
  LatestState s;
  s.frame_sequence = 41;
  s.track_count = 2;
  s.tracks[1].position_m[2] = 1.5f;
  s.last_setpoint.board_x_m = 0.25f;
  block.write(s);
  s.frame_sequence = 42;
  block.write(s);
  const auto got = block.read();
  ASSERT_TRUE(got.has_value());
  EXPECT_EQ(got->frame_sequence, 42u);
  EXPECT_EQ(got->track_count, 2u);
  EXPECT_FLOAT_EQ(got->tracks[1].position_m[2], 1.5f);
  EXPECT_FLOAT_EQ(got->last_setpoint.board_x_m, 0.25f);
  EXPECT_EQ(block.version(), 2u);
}

struct TelemetryMemory {
  explicit TelemetryMemory(std::uint32_t capacity)
      : memory(::operator new(TelemetryRing::bytes_for(capacity), std::align_val_t{64})),
        ring(TelemetryRing::construct_at(memory, capacity)) {}
  ~TelemetryMemory() { ::operator delete(memory, std::align_val_t{64}); }
  void* memory;
  TelemetryRing* ring;
};

StageTimestamps stamps(std::uint64_t seq) {
  StageTimestamps t;
  t.frame_sequence = seq;
  for (int i = 0; i < static_cast<int>(Stage::count); ++i) t.t_ns[i] = seq * 100 + static_cast<std::uint64_t>(i);
  return t;
}

TEST(ShmTelemetry, ReaderSeesEntriesInOrder) {
  TelemetryMemory m(8);
  TelemetryRing::Cursor cursor;
  EXPECT_FALSE(m.ring->read(cursor).has_value());
  for (std::uint64_t s = 0; s < 5; ++s) m.ring->write(stamps(s));
  for (std::uint64_t s = 0; s < 5; ++s) {
    const auto got = m.ring->read(cursor);
    ASSERT_TRUE(got.has_value());
    EXPECT_EQ(got->frame_sequence, s);
    EXPECT_EQ(got->t_ns[static_cast<int>(Stage::setpoint_sent)], s * 100 + 5);
  }
  EXPECT_FALSE(m.ring->read(cursor).has_value());
  EXPECT_EQ(cursor.lost, 0u);
}

TEST(ShmTelemetry, WriterOverwritesOldestAndReaderCountsTheLoss) {
  TelemetryMemory m(4);
  TelemetryRing::Cursor cursor;
  for (std::uint64_t s = 0; s < 10; ++s) m.ring->write(stamps(s));  // 6 overwritten
  const auto first = m.ring->read(cursor);
  ASSERT_TRUE(first.has_value());
  EXPECT_EQ(first->frame_sequence, 6u);
  EXPECT_EQ(cursor.lost, 6u);
  int rest = 0;
  while (m.ring->read(cursor)) ++rest;
  EXPECT_EQ(rest, 3);
  EXPECT_EQ(m.ring->written(), 10u);
}

TEST(ShmTelemetry, IndependentReadersKeepTheirOwnCursor) {
  TelemetryMemory m(4);
  TelemetryRing::Cursor a, b;
  m.ring->write(stamps(1));
  ASSERT_TRUE(m.ring->read(a).has_value());
  m.ring->write(stamps(2));
  EXPECT_EQ(m.ring->read(b)->frame_sequence, 1u);
  EXPECT_EQ(m.ring->read(a)->frame_sequence, 2u);
  EXPECT_EQ(m.ring->read(b)->frame_sequence, 2u);
}

}  // namespace
}  // namespace dartcatch::shm
