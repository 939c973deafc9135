// Hot-path rule, proven: after warm-up the pipeline's threads (capture, detector workers,
// tracker) allocate nothing over more than 10 000 frames of the simulated cell at 100 fps.
// The simulated cameras' sensor threads and the simulated robot stand in for hardware and are
// not pipeline threads; they are not counted (docs/pipeline.md, "Hot-path rules").
#include <gtest/gtest.h>

#include <cstdio>
#include <thread>

#include "dartcatch/rt/runtime/allocation_probe.hpp"  // counts hot-path allocations: this file only
#include "dartcatch/rt/runtime/hot_path.hpp"
#include "dartcatch/tools/live_run.hpp"
#include "shm_test_names.hpp"

namespace dartcatch {
namespace {

TEST(LivePipelineAllocations, NoneAfterWarmupOverTenThousandFrames) {
  ASSERT_TRUE(rt::hot_path::counting_enabled());
  tools::RunConfig config;
#if defined(__SANITIZE_THREAD__) || defined(__SANITIZE_ADDRESS__)
  // A sanitizer slows the simulated cameras' rendering: fewer frames, at a rate they keep up
  // with (the 10 000-frame proof is the plain build's).
  config.sim.scene.fps = 10.0;
  config.pipeline.pairing.max_wait_ns = 300'000'000;
  config.duration_s = 21.0;
  const std::uint64_t min_frames = 380;
#else
  config.duration_s = 52.0;  // 100 fps x 2 cameras x (52 - 1 s warm-up) = 10 200 frames
  const std::uint64_t min_frames = 10'000 + 200;
#endif
  config.sim.scene.seed = 36;
  config.pipeline.shm_prefix = test::unique_shm_name();
  const auto result = tools::run_live(config);
  ASSERT_TRUE(result) << result.error().message;
  const tools::RunSummary& s = result->summary;
  std::printf("%s", tools::format_summary(s).c_str());
  ASSERT_TRUE(s.allocations_counted);
  EXPECT_GE(s.frames, min_frames);
  EXPECT_EQ(s.allocations_after_warmup, 0u);
  EXPECT_EQ(s.camera_drops + s.camera_underruns + s.transport_lost, 0u);
  EXPECT_LE(s.frames_late * 200, s.frames) << "scheduling losses must stay rare";
#if !defined(__SANITIZE_THREAD__) && !defined(__SANITIZE_ADDRESS__)
  EXPECT_GT(s.throws, 10);
  EXPECT_EQ(s.throws_tracked, s.throws);  // 10 fps under a sanitizer is too few frames to track
#endif
}

// The probe counts: an allocation on a thread marked hot is seen (so the zero above means
// something).
TEST(LivePipelineAllocations, TheProbeSeesAnAllocationOnAHotThread) {
  const std::uint64_t before = rt::hot_path::allocations();
  std::thread([] {
    rt::hot_path::mark_this_thread_hot();
    // A direct call of operator new: unlike a new-expression, the compiler may not elide it.
    void* p = ::operator new(16);
    ::operator delete(p);
  }).join();
  EXPECT_EQ(rt::hot_path::allocations(), before + 1);
}

}  // namespace
}  // namespace dartcatch
