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

// One recording for the suite: rendering 50 throws is most of the test's time.
class Pipeline : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir;
    sim::SceneConfig scene;
    scene.throws = 50;
    scene.seed = 4242;
    scene.fps = 50.0;
    scene.wobble_max_deg = 5.0;
    written_ = sim::write_scene_recording(dir_->path, scene).has_value();
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static TempDir* dir_;
  static bool written_;
};
TempDir* Pipeline::dir_ = nullptr;
bool Pipeline::written_ = false;

TEST_F(Pipeline, FriendlySceneMeetsTheAccuracyGoals) {
  ASSERT_TRUE(written_);
  const auto result = tools::replay_recording(dir_->path, tools::PipelineConfig{});
  ASSERT_TRUE(result) << result.error().message;
  ASSERT_EQ(result->impacts.size(), 50u);
  const tools::Evaluation ev = tools::evaluate(result->impacts, result->predictions);
  std::printf("%s", tools::format_evaluation_table(ev).c_str());
  const tools::EvaluationSummary& s = ev.summary;
  EXPECT_EQ(s.tracked, 50);
  EXPECT_LE(s.last_error_cm.median, 0.7);  // issue 10's goal for steady throws
  EXPECT_LE(s.last_error_cm.p90, 2.0);
  EXPECT_GE(s.first_lead_ms.median, 150.0);
  // The default (per-camera-swing) model's reported uncertainty is honest (issue 10): mean NEES
  // of the last estimate near 2, and not the 100 % inside the 1σ ellipse of an inflated one.
  EXPECT_GE(s.mean_last_nees, 1.5);
  EXPECT_LE(s.mean_last_nees, 2.5);
  EXPECT_GE(s.inside_1sigma, 0.30);
  EXPECT_LE(s.inside_1sigma, 0.50);
}

// The paper's Approach 1 stays available and keeps its figures.
TEST_F(Pipeline, ViewlineMidpointModelStillMeetsTheAccuracyGoals) {
  ASSERT_TRUE(written_);
  tools::PipelineConfig config;
  config.stereo.model = rt::MeasurementModel::viewline_midpoint;
  const auto result = tools::replay_recording(dir_->path, config);
  ASSERT_TRUE(result) << result.error().message;
  const tools::Evaluation ev = tools::evaluate(result->impacts, result->predictions);
  std::printf("%s", tools::format_evaluation_table(ev).c_str());
  EXPECT_EQ(ev.summary.tracked, 50);
  EXPECT_LE(ev.summary.last_error_cm.median, 1.0);
  EXPECT_LE(ev.summary.last_error_cm.p90, 2.0);
}

// The fast detector replaced the reference in replay: the predictions, and so every accuracy
// figure, must be exactly the reference's.
TEST_F(Pipeline, FastDetectorGivesExactlyTheReferencePredictions) {
  ASSERT_TRUE(written_);
  tools::PipelineConfig reference_config;
  reference_config.detector_implementation = rt::DetectorImplementation::reference;
  const auto reference = tools::replay_recording(dir_->path, reference_config);
  const auto fast = tools::replay_recording(dir_->path, tools::PipelineConfig{});
  ASSERT_TRUE(reference && fast);
  EXPECT_EQ(reference->detector, "reference");
  EXPECT_NE(fast->detector, "reference");
  std::printf("reference vs %s: %zu predictions, %llu candidates\n", fast->detector.c_str(),
              fast->predictions.size(), static_cast<unsigned long long>(fast->counts.detections));
  EXPECT_EQ(reference->counts.detections, fast->counts.detections);
  ASSERT_FALSE(reference->predictions.empty());
  EXPECT_TRUE(reference->predictions == fast->predictions);
}

}  // namespace
}  // namespace dartcatch
