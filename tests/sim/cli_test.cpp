// The dartcatch subcommands as a user runs them: a small scene through sim, replay, eval and
// demo, and the exit codes and messages of bad usage and damaged input.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "dartcatch/tools/commands.hpp"

namespace dartcatch::tools {
namespace {

namespace fs = std::filesystem;

struct TempDir {
  fs::path path = fs::temp_directory_path() / ("dartcatch_cli_" + std::to_string(::getpid()));
  TempDir() { fs::create_directories(path); }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

int call(int (*command)(Args), std::vector<std::string> args) {
  std::vector<std::string_view> views(args.begin(), args.end());
  return command(Args(views.data(), views.size()));
}

TEST(Cli, SimReplayEvalOnASmallScene) {
  TempDir dir;
  const std::string rec = (dir.path / "rec").string(), pred = (dir.path / "p.csv").string();
  ASSERT_EQ(call(run_sim, {"--out", rec, "--throws", "3", "--seed", "5"}), 0);
  ASSERT_EQ(call(run_replay, {rec, "--predictions", pred}), 0);
  testing::internal::CaptureStdout();
  const std::string json = (dir.path / "s.json").string(), svg = (dir.path / "h.svg").string();
  ASSERT_EQ(call(run_eval, {rec, pred, "--json", json, "--svg", svg}), 0);
  const std::string table = testing::internal::GetCapturedStdout();
  EXPECT_NE(table.find("throws tracked: 3 of 3"), std::string::npos) << table;
  std::ifstream in(json);
  const std::string summary((std::istreambuf_iterator<char>(in)), {});
  EXPECT_NE(summary.find("\"tracked\": 3"), std::string::npos) << summary;
  std::ifstream picture(svg);
  const std::string svg_text((std::istreambuf_iterator<char>(picture)), {});
  EXPECT_NE(svg_text.find("<svg"), std::string::npos);
  EXPECT_NE(svg_text.find("throw 2:"), std::string::npos);
}

TEST(Cli, DemoWritesTablesAndPictures) {
  TempDir dir;
  testing::internal::CaptureStdout();
  ASSERT_EQ(call(run_demo, {"--out", dir.path.string(), "--throws", "2"}), 0);
  const std::string out = testing::internal::GetCapturedStdout();
  EXPECT_NE(out.find("== friendly scene"), std::string::npos);
  EXPECT_NE(out.find("== wobbly scene"), std::string::npos);
  for (const char* f : {"friendly-hits.svg", "wobbly-hits.svg", "friendly-predictions.csv", "wobbly-summary.json"}) {
    EXPECT_TRUE(fs::exists(dir.path / f)) << f;
  }
}

TEST(Cli, BadUsageExitsWithTwoAndSaysWhat) {
  testing::internal::CaptureStderr();
  EXPECT_EQ(call(run_sim, {"--throws", "3"}), 2);  // no --out
  EXPECT_EQ(call(run_sim, {"--out", "/tmp/x", "--throws", "many"}), 2);
  EXPECT_EQ(call(run_sim, {"--out", "/tmp/x", "--fps", "5000"}), 2);
  EXPECT_EQ(call(run_replay, {"/tmp/x"}), 2);  // no --predictions
  EXPECT_EQ(call(run_eval, {"/tmp/x"}), 2);    // no FILE
  EXPECT_EQ(call(run_demo, {"--bogus"}), 2);
  EXPECT_EQ(call(run_demo, {"--out", "/tmp/dartcatch_never_made", "--fps", "0"}), 2);  // validated like sim
  EXPECT_FALSE(std::filesystem::exists("/tmp/dartcatch_never_made"));
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("--out DIR is required"), std::string::npos) << err;
  EXPECT_NE(err.find("option --throws: 'many' is not a valid number"), std::string::npos) << err;
  EXPECT_NE(err.find("dartcatch sim: --fps must be 1..1000"), std::string::npos) << err;
  EXPECT_NE(err.find("dartcatch demo: --fps must be 1..1000"), std::string::npos) << err;
  EXPECT_NE(err.find("missing argument FILE"), std::string::npos) << err;
  EXPECT_NE(err.find("unknown option --bogus"), std::string::npos) << err;
}

TEST(Cli, HelpExitsWithZero) {
  testing::internal::CaptureStdout();
  EXPECT_EQ(call(run_replay, {"--help"}), 0);
  const std::string out = testing::internal::GetCapturedStdout();
  EXPECT_NE(out.find("usage: dartcatch replay DIR"), std::string::npos) << out;
}

TEST(Cli, ReplayOfADamagedRecordingNamesTheFile) {
  TempDir dir;
  const std::string rec = (dir.path / "rec").string();
  ASSERT_EQ(call(run_sim, {"--out", rec, "--throws", "1", "--seed", "9"}), 0);
  // Truncate one frame: the replay must stop with a message naming it, not skip it.
  fs::path victim;
  for (const auto& entry : fs::directory_iterator(dir.path / "rec" / "cam1")) {
    if (entry.path().extension() == ".pgm") victim = entry.path();
  }
  ASSERT_FALSE(victim.empty());
  fs::resize_file(victim, 1000);
  testing::internal::CaptureStderr();
  EXPECT_EQ(call(run_replay, {rec, "--predictions", (dir.path / "p.csv").string()}), 1);
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find(victim.filename().string()), std::string::npos) << err;
  EXPECT_NE(err.find("frames.csv:"), std::string::npos) << err;
}

}  // namespace
}  // namespace dartcatch::tools
