// The latency profiler's join of the tracker's records and the CAN TX records into one row per
// trigger (latency_join.hpp), on made-up records: either ring first, a setpoint never stamped,
// a tracker record lost, a CAN TX record whose row was already handed out, no CAN at all.
#include <gtest/gtest.h>

#include <vector>

#include "dartcatch/tools/latency_join.hpp"

namespace dartcatch::tools {
namespace {

shm::StageTimestamps stages(std::uint64_t seq, bool setpoint) {
  shm::StageTimestamps t;
  t.frame_sequence = seq;
  t.t_ns[0] = 1'000'000'000 + seq * 10'000'000;
  t.t_ns[2] = t.t_ns[0] + 2'000'000;
  if (setpoint) {
    t.t_ns[5] = t.t_ns[2] + 100'000;
    t.flags = shm::stage_flag_setpoint;
  }
  return t;
}

shm::CanTxStamp can_tx(std::uint64_t seq) {
  const shm::StageTimestamps t = stages(seq, true);
  return {seq, t.t_ns[0], t.t_ns[5] - 2'000, t.t_ns[5] + 30'000, static_cast<std::uint32_t>(seq), 0};
}

std::vector<TriggerRow> take(CanTxJoin& join) {
  std::vector<TriggerRow> rows;
  while (auto r = join.next()) rows.push_back(*r);
  return rows;
}

TEST(CanTxJoin, JoinsByTriggerSequenceWhicheverRingIsReadFirst) {
  CanTxJoin join;
  join.set_can_active(true);
  // One drain: the tracker's ring has trigger 1; the CAN TX ring has 1 and already 2, whose
  // tracker record comes with the next drain.
  join.add(stages(1, true));
  EXPECT_TRUE(take(join).empty());  // 1 waits for its CAN TX record
  join.add(can_tx(1));
  join.add(can_tx(2));
  auto rows = take(join);
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].stages.frame_sequence, 1u);
  EXPECT_EQ(rows[0].can_tx_ns, can_tx(1).tx_ns);
  EXPECT_EQ(rows[0].setpoint_handed_ns, can_tx(1).handed_ns);
  join.add(stages(2, true));  // the next drain
  rows = take(join);
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].stages.frame_sequence, 2u);
  EXPECT_EQ(rows[0].can_tx_ns, can_tx(2).tx_ns);
  EXPECT_EQ(join.joined(), 2u);
  EXPECT_EQ(join.unjoined(), 0u);
  EXPECT_EQ(join.waiting(), 0u);
}

TEST(CanTxJoin, RowsWithoutASetpointPassAndAnUnstampedSetpointSettlesOnALaterStamp) {
  CanTxJoin join;
  join.set_can_active(true);
  join.add(stages(1, false));
  join.add(stages(2, true));   // its frame will never be stamped (say the send failed)
  join.add(stages(3, false));
  auto rows = take(join);
  ASSERT_EQ(rows.size(), 1u);  // 1 has no setpoint; 2 waits, 3 queues behind it (trigger order)
  EXPECT_EQ(rows[0].stages.frame_sequence, 1u);
  join.add(stages(4, true));
  join.add(can_tx(4));         // a later trigger's stamp: 2's will never come
  rows = take(join);
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[0].stages.frame_sequence, 2u);
  EXPECT_EQ(rows[0].can_tx_ns, 0u);
  EXPECT_EQ(rows[1].stages.frame_sequence, 3u);
  EXPECT_EQ(rows[2].stages.frame_sequence, 4u);
  EXPECT_NE(rows[2].can_tx_ns, 0u);
}

TEST(CanTxJoin, RecordsThatCannotJoinAreCounted) {
  CanTxJoin join;
  join.set_can_active(true);
  join.add(can_tx(5));        // early; then trigger 5's record is lost, 6's comes
  join.add(stages(6, true));
  EXPECT_EQ(join.unjoined(), 1u);
  join.add(can_tx(6));
  ASSERT_EQ(take(join).size(), 1u);
  join.add(can_tx(6));        // again, after its row was handed out
  join.add(can_tx(3));        // older than anything waiting
  EXPECT_EQ(join.unjoined(), 3u);
  join.add(can_tx(9));        // early, and the appliance stops before trigger 9's record
  join.finish();
  EXPECT_EQ(join.unjoined(), 4u);
  EXPECT_EQ(join.joined(), 1u);
}

TEST(CanTxJoin, WithoutCanNothingWaitsAndTheWaitIsBounded) {
  CanTxJoin no_can;  // in-process sink: setpoints are never stamped
  for (std::uint64_t n = 0; n < 5; ++n) no_can.add(stages(n, true));
  EXPECT_EQ(take(no_can).size(), 5u);

  CanTxJoin bounded(3);  // CAN active, but the sink stopped stamping
  bounded.set_can_active(true);
  for (std::uint64_t n = 0; n < 5; ++n) bounded.add(stages(n, true));
  EXPECT_EQ(take(bounded).size(), 2u);  // down to the bound
  EXPECT_EQ(bounded.waiting(), 3u);
}

}  // namespace
}  // namespace dartcatch::tools
