// `dartcatch run` over the real GigE Vision path: deploy/examples/fake-gige.yaml starts two
// simulated GigE cameras in a private network namespace (the command makes it itself), the
// Aravis driver streams the simulated scene from them into the pipeline, and the simulated
// robot takes the setpoints. Runs the installed command as a user would, for 10 s.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>

#include "dartcatch/drivers/recording.hpp"
#include "run_command.hpp"
#include "source_tree.hpp"

namespace dartcatch::test {
namespace {

namespace fs = std::filesystem;
const fs::path kSourceRoot = dartcatch::test::source_root();

long long json_number(const std::string& json, const std::string& key) {
  std::smatch m;
  if (!std::regex_search(json, m, std::regex("\"" + key + "\": (-?[0-9]+)"))) return -1;
  return std::stoll(m[1].str());
}

TEST(FakeGigeRun, TracksEveryThrowOverGigEVisionForTenSeconds) {
  const fs::path summary = fs::path(::testing::TempDir()) / "fake-gige-summary.json";
  fs::remove(summary);
  const std::string command = std::string(DARTCATCH_BINARY) + " run --config " +
                              (kSourceRoot / "deploy/examples/fake-gige.yaml").string() +
                              " --duration 10 --summary-json " + summary.string() + " 2>&1";
  std::FILE* pipe = popen(command.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::string output;
  char buffer[4096];
  while (std::fgets(buffer, sizeof buffer, pipe) != nullptr) output += buffer;
  const int status = pclose(pipe);
  std::printf("%s", output.c_str());
  ASSERT_EQ(status, 0) << output;

  std::ifstream in(summary);
  ASSERT_TRUE(in.good()) << "no summary at " << summary;
  std::stringstream text;
  text << in.rdbuf();
  const std::string json = text.str();
  const long long throws = json_number(json, "throws");
  EXPECT_GE(throws, 5);  // a 10 s scene holds 7 (one per ~1.4 s)
  EXPECT_EQ(json_number(json, "throws_tracked"), throws);
  EXPECT_GT(json_number(json, "frames"), 0);
  // The frames came through the Aravis driver from the simulated GigE cameras.
  EXPECT_NE(output.find("simulated GigE cell"), std::string::npos);
  EXPECT_NE(output.find("camera cam0 ("), std::string::npos);
  EXPECT_NE(output.find("camera cam1 ("), std::string::npos);
}

TEST(FakeGigeCameras, CamerasCommandListsBothSimulatedCamerasWithTheirFeatures) {
  const std::string command = std::string(DARTCATCH_BINARY) + " cameras --fake 2>&1";
  std::FILE* pipe = popen(command.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::string output;
  char buffer[4096];
  while (std::fgets(buffer, sizeof buffer, pipe) != nullptr) output += buffer;
  const int status = pclose(pipe);
  std::printf("%s", output.c_str());
  EXPECT_EQ(status, 0) << output;
  for (const char* want : {"Aravis-Fake-DC0", "serial DC0, address 127.0.0.1", "Aravis-Fake-DC1",
                           "serial DC1, address 127.0.0.2", "2 camera(s) found, 2 usable"}) {
    EXPECT_NE(output.find(want), std::string::npos) << want;
  }
  EXPECT_EQ(output.find("MISSING"), std::string::npos);
}

// Recorded over GigE and from the simulated cameras, the same scene is the same recording:
// triggers, frames (pixels bit-exact where complete) and truth.
TEST(FakeGigeRecord, RecordingOverGigEEqualsTheSimulatedCamerasRecordingOfTheSameScene) {
  const fs::path tmp = ::testing::TempDir();
  const fs::path gige = tmp / "record-gige", simulated = tmp / "record-sim", sim_config = tmp / "record-sim.yaml";
  fs::remove_all(gige);
  fs::remove_all(simulated);
  std::ofstream(sim_config) << "cameras: sim\n";
  int status = 0;
  const std::string base = std::string(DARTCATCH_BINARY) + " record --duration 2 --config ";
  const std::string out_gige = run_command(base + (kSourceRoot / "deploy/examples/fake-gige.yaml").string() +
                                               " --out " + gige.string(), &status);
  std::printf("%s", out_gige.c_str());
  ASSERT_EQ(status, 0) << out_gige;
  const std::string out_sim = run_command(base + sim_config.string() + " --out " + simulated.string(), &status);
  ASSERT_EQ(status, 0) << out_sim;

  auto a = read_recording(gige);
  auto b = read_recording(simulated);
  ASSERT_TRUE(a.has_value()) << a.error().message;
  ASSERT_TRUE(b.has_value()) << b.error().message;
  ASSERT_EQ(a->cameras.size(), 2u);
  EXPECT_EQ(a->triggers.size(), 200u);
  ASSERT_EQ(a->triggers.size(), b->triggers.size());
  for (std::size_t i = 0; i < a->triggers.size(); ++i) EXPECT_EQ(a->triggers[i].t_ns, b->triggers[i].t_ns);
  EXPECT_EQ(a->truth.size(), b->truth.size());
  for (std::size_t c = 0; c < 2; ++c) {
    std::map<std::int64_t, const FrameRow*> sim_rows;
    for (const FrameRow& r : b->cameras[c].frames) sim_rows[r.seq] = &r;
    int same = 0, complete = 0;
    for (const FrameRow& r : a->cameras[c].frames) {
      if (r.status != FrameStatus::ok) continue;
      ++complete;
      const auto found = sim_rows.find(r.seq);
      ASSERT_NE(found, sim_rows.end()) << "seq " << r.seq;
      // The exposure the driver mapped from the camera's clock: the simulated camera's, within µs.
      EXPECT_NEAR(static_cast<double>(r.t_ns), static_cast<double>(found->second->t_ns), 100'000.0) << "seq " << r.seq;
      auto pa = load_frame(gige, a->cameras[c], r);
      auto pb = load_frame(simulated, b->cameras[c], *found->second);
      ASSERT_TRUE(pa && pb);
      same += pa->pixels == pb->pixels ? 1 : 0;
    }
    EXPECT_GE(complete, 190) << "cam" << c;
    EXPECT_EQ(same, complete) << "cam" << c;
  }
}

}  // namespace
}  // namespace dartcatch::test
