// The live pipeline's side of the CAN TX stamps, without running it: LivePipeline::create hands
// a sink that reports transmit stamps a listener writing into camera 0's segment and marks the
// segment's CAN TX counters active; what the sink reports there an observer in another process
// reads; destroying the pipeline detaches the listener before its segments go. A sink that
// does not report (the in-process one) leaves the CAN TX ring inactive.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <optional>

#include "dartcatch/drivers/setpoint/recording_sink.hpp"
#include "dartcatch/rt/pipeline/live_pipeline.hpp"
#include "dartcatch/shm/observer.hpp"
#include "shm_test_names.hpp"
#include "test_rig.hpp"

namespace dartcatch {
namespace {

// A small lens: the pipeline is only built, never fed frames.
CameraModel camera_at(const Eigen::Vector3d& centre, const Eigen::Vector3d& target) {
  CameraCalibration lens;
  lens.image_width = 64;
  lens.image_height = 48;
  lens.camera_matrix << 70.0, 0.0, 32.0, 0.0, 70.0, 24.0, 0.0, 0.0, 1.0;
  lens.distortion = {0.0, 0.0, 0.0, 0.0, 0.0};
  return CameraModel(test::looking_at(lens, centre, target));
}

// Never started: the pipeline is only built and destroyed.
class IdleCamera final : public camera::Camera {
 public:
  const camera::CameraInfo& info() const override { return info_; }
  Result<void> start() override { return fail("IdleCamera is not started in this test"); }
  void stop() override {}
  void set_frame_handler(camera::FrameHandler*) override {}
  bool queue_buffer(const camera::FrameBuffer&) override { return false; }
  std::optional<camera::CapturedFrame> wait_frame(std::int64_t) override { return std::nullopt; }
  std::optional<camera::FrameBuffer> take_back_buffer() override { return std::nullopt; }
  bool request_window(const SensorWindow&) override { return true; }
  camera::CameraCounters counters() const override { return {}; }

 private:
  camera::CameraInfo info_{"idle", 64, 48};
};

// Reports transmit stamps, as the CAN sink does; keeps the listener it was given.
class StampingSink final : public setpoint::SetpointSink {
 public:
  void offer(const setpoint::Setpoint&) noexcept override {}
  setpoint::SinkCounters counters() const noexcept override { return {}; }
  bool set_transmit_listener(setpoint::TransmitListener* l) noexcept override {
    listener = l;
    ++calls;
    return true;
  }
  setpoint::TransmitListener* listener = nullptr;
  int calls = 0;
};

struct Rig {
  IdleCamera a, b;
  std::vector<camera::Camera*> cameras() { return {&a, &b}; }
  static std::vector<CameraModel> models() {
    const Eigen::Vector3d look(0.0, 0.12, 1.45);
    return {camera_at({0.45, 0.0, 0.02}, look), camera_at({-0.45, 0.01, 0.02}, look)};
  }
};

rt::LivePipelineConfig config_for(const std::string& prefix) {
  rt::LivePipelineConfig c;
  c.shm_prefix = prefix;
  c.detector_workers = 1;
  c.pool_slots = 4;
  return c;
}

TEST(PipelineTransmitWiring, StampsOfASinkThatReportsThemReachCameraZerosSegment) {
  const std::string prefix = test::unique_shm_name();
  Rig rig;
  StampingSink sink;
  {
    auto pipeline = rt::LivePipeline::create(config_for(prefix), rig.cameras(), Rig::models(), sink);
    ASSERT_TRUE(pipeline.has_value()) << pipeline.error().message;
    ASSERT_NE(sink.listener, nullptr);
    auto observer = shm::Observer::observe(prefix + "-cam0");
    ASSERT_TRUE(observer.has_value()) << observer.error().message;
    EXPECT_EQ(observer->can_tx_counters().active.load(), 1u);

    setpoint::TransmitStamp s;
    s.trigger_sequence = 41;
    s.trigger_ns = 5'000'000;
    s.handed_ns = 9'000'000;
    s.transmit_ns = 9'040'000;
    s.setpoint_sequence = 7;
    sink.listener->on_transmitted(s);
    sink.listener->on_counts({3, 1, 0});
    shm::CanTxRing::Cursor cursor;
    const auto r = observer->can_tx().read(cursor);
    ASSERT_TRUE(r.has_value());
    EXPECT_EQ(r->trigger_sequence, 41u);
    EXPECT_EQ(r->tx_ns - r->handed_ns, 40'000u);
    EXPECT_EQ(observer->can_tx_counters().setpoints_sent.load(), 3u);
    EXPECT_EQ(observer->can_tx_counters().stamped.load(), 1u);
    // Camera 1's segment carries no CAN TX: the profiler reads camera 0's.
    auto other = shm::Observer::observe(prefix + "-cam1");
    ASSERT_TRUE(other.has_value());
    EXPECT_EQ(other->can_tx_counters().active.load(), 0u);
  }
  EXPECT_EQ(sink.listener, nullptr);  // detached before the segments went
  EXPECT_EQ(sink.calls, 2);
}

// `dartcatch run` puts a RecordingSink in front of the CAN sink: the stamps still get through.
TEST(PipelineTransmitWiring, ARecordingSinkInFrontPassesTheListenerOn) {
  const std::string prefix = test::unique_shm_name();
  Rig rig;
  StampingSink sink;
  setpoint::RecordingSink recorded(sink, 4);
  {
    auto pipeline = rt::LivePipeline::create(config_for(prefix), rig.cameras(), Rig::models(), recorded);
    ASSERT_TRUE(pipeline.has_value()) << pipeline.error().message;
    ASSERT_NE(sink.listener, nullptr);
    auto observer = shm::Observer::observe(prefix + "-cam0");
    ASSERT_TRUE(observer.has_value());
    EXPECT_EQ(observer->can_tx_counters().active.load(), 1u);
  }
  EXPECT_EQ(sink.listener, nullptr);
}

TEST(PipelineTransmitWiring, InProcessSinkLeavesTheCanTxRingInactive) {
  const std::string prefix = test::unique_shm_name();
  Rig rig;
  setpoint::InProcessSink sink;
  auto pipeline = rt::LivePipeline::create(config_for(prefix), rig.cameras(), Rig::models(), sink);
  ASSERT_TRUE(pipeline.has_value()) << pipeline.error().message;
  auto observer = shm::Observer::observe(prefix + "-cam0");
  ASSERT_TRUE(observer.has_value());
  EXPECT_EQ(observer->can_tx_counters().active.load(), 0u);
  EXPECT_EQ(observer->can_tx().written(), 0u);
}

}  // namespace
}  // namespace dartcatch
