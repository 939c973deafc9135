// The vertical slice end to end: a 50-throw friendly scene at 50 fps (wobble <= 5 deg) through
// renderer -> recording -> detector -> stereo tracker -> evaluation, against the goals.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>

#include "dartcatch/drivers/sim/cell.hpp"
#include "dartcatch/tools/evaluation.hpp"
#include "dartcatch/tools/replay_engine.hpp"

namespace dartcatch {
namespace {

struct TempDir {
  std::filesystem::path path =
      std::filesystem::temp_directory_path() / ("dartcatch_pipeline_" + std::to_string(::getpid()));
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
};

TEST(Pipeline, FriendlySceneMeetsTheAccuracyGoals) {
  TempDir dir;
  sim::SceneConfig scene;
  scene.throws = 50;
  scene.seed = 4242;
  scene.fps = 50.0;
  scene.wobble_max_deg = 5.0;
  ASSERT_TRUE(sim::write_scene_recording(dir.path, scene));
  const auto result = tools::replay_recording(dir.path, tools::PipelineConfig{});
  ASSERT_TRUE(result) << result.error().message;
  ASSERT_EQ(result->impacts.size(), 50u);
  const tools::Evaluation ev = tools::evaluate(result->impacts, result->predictions);
  std::printf("%s", tools::format_evaluation_table(ev).c_str());
  const tools::EvaluationSummary& s = ev.summary;
  EXPECT_EQ(s.tracked, 50);
  EXPECT_LE(s.last_error_cm.median, 1.0);
  EXPECT_LE(s.last_error_cm.p90, 2.0);
  EXPECT_GE(s.first_lead_ms.median, 150.0);
}

}  // namespace
}  // namespace dartcatch
