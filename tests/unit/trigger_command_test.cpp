// `dartcatch trigger` as a user runs it: monitor writes every event of the simulated line into
// its trigger log, in order, and refuses bad settings and unknown sources with a message.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include "run_command.hpp"

namespace dartcatch::test {
namespace {

namespace fs = std::filesystem;

TEST(TriggerCommand, MonitorLogsEveryPulseOfTheSimulatedLineInOrder) {
  const fs::path log = fs::path(::testing::TempDir()) / "trigger-monitor.csv";
  fs::remove(log);
  int status = 0;
  const std::string out =
      run_command(std::string(DARTCATCH_BINARY) + " trigger monitor --source sim --rate 1000 --count 200 --log " + log.string(), &status);
  ASSERT_EQ(status, 0) << out;
  EXPECT_NE(out.find("200 events"), std::string::npos) << out;
  std::ifstream in(log);
  std::string line;
  ASSERT_TRUE(std::getline(in, line));
  EXPECT_EQ(line, "seq,host_ns,uncertainty_ns,device_ns,source,quality");
  long long expected = 0, last_ns = 0;
  while (std::getline(in, line)) {
    long long seq = 0, ns = 0;
    ASSERT_EQ(std::sscanf(line.c_str(), "%lld,%lld,", &seq, &ns), 2) << line;
    EXPECT_EQ(seq, expected++);
    EXPECT_GT(ns, last_ns);
    last_ns = ns;
    EXPECT_NE(line.find(",simulated,scheduled"), std::string::npos) << line;
  }
  EXPECT_EQ(expected, 200);
}

TEST(TriggerCommand, BadSettingsAndUnknownSourcesAreRefusedWithAMessage) {
  int status = 0;
  std::string out = run_command(std::string(DARTCATCH_BINARY) + " trigger monitor --rate 100 --width-us 20000 --count 1", &status);
  EXPECT_NE(status, 0);
  EXPECT_NE(out.find("pulse width"), std::string::npos) << out;
  out = run_command(std::string(DARTCATCH_BINARY) + " trigger monitor --source laser --count 1", &status);
  EXPECT_NE(status, 0);
  EXPECT_NE(out.find("--source must be sim, gpio or usb"), std::string::npos) << out;
  out = run_command(std::string(DARTCATCH_BINARY) + " trigger frobnicate", &status);
  EXPECT_NE(status, 0);
  EXPECT_NE(out.find("unknown subcommand"), std::string::npos) << out;
}

}  // namespace
}  // namespace dartcatch::test
