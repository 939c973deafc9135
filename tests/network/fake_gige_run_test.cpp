// `dartcatch run` over the real GigE Vision path: deploy/examples/fake-gige.yaml starts two
// simulated GigE cameras in a private network namespace (the command makes it itself), the
// Aravis driver streams the simulated scene from them into the pipeline, and the simulated
// robot takes the setpoints. Runs the installed command as a user would, for 10 s.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

namespace dartcatch::test {
namespace {

namespace fs = std::filesystem;
const fs::path kSourceRoot = fs::path(__FILE__).parent_path().parent_path().parent_path();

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

}  // namespace
}  // namespace dartcatch::test
