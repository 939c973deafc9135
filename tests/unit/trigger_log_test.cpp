// The trigger-timestamp log (docs/trigger.md "Trigger log"): the monitor's rows read back
// exactly; every kind of bad line refused with file:line and the column; the shipped logs parse.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "dartcatch/drivers/trigger/trigger_log.hpp"
#include "source_tree.hpp"

namespace dartcatch::trigger {
namespace {

namespace fs = std::filesystem;
const fs::path kLogs = dartcatch::test::source_root() / "tests" / "data" / "trigger_logs";

fs::path write(const std::string& name, const std::string& text) {
  const fs::path file = fs::path(::testing::TempDir()) / name;
  std::ofstream(file) << text;
  return file;
}

TEST(TriggerLog, RowsReadBackExactly) {
  std::vector<TriggerEvent> events;
  for (int i = 0; i < 4; ++i) {
    TriggerEvent e;
    e.sequence = i == 3 ? 7 : i;  // a gap: events 3..6 lost
    e.host_ns = 5'000'000'000 + 10'000'000LL * e.sequence + 13 * i;
    e.uncertainty_ns = 250 * i;
    e.device_ns = i == 0 ? -1 : 123'456'789 + i;
    e.source = i % 2 ? TriggerSourceKind::usb_controller : TriggerSourceKind::gpio;
    e.quality = i % 2 ? TimestampQuality::device_mapped : TimestampQuality::measured_edge;
    events.push_back(e);
  }
  std::string text = std::string(kTriggerLogHeader) + "\n";
  for (const auto& e : events) text += trigger_log_row(e) + "\n";
  auto read = read_trigger_log(write("ok.csv", text));
  ASSERT_TRUE(read.has_value()) << read.error().message;
  ASSERT_EQ(read->size(), events.size());
  for (std::size_t i = 0; i < events.size(); ++i) {
    EXPECT_EQ((*read)[i].sequence, events[i].sequence);
    EXPECT_EQ((*read)[i].host_ns, events[i].host_ns);
    EXPECT_EQ((*read)[i].uncertainty_ns, events[i].uncertainty_ns);
    EXPECT_EQ((*read)[i].device_ns, events[i].device_ns);
    EXPECT_EQ((*read)[i].source, events[i].source);
    EXPECT_EQ((*read)[i].quality, events[i].quality);
  }
  EXPECT_EQ(trigger_log_row(events[1]), "1,5010000013,250,123456790,usb,device-mapped");
}

TEST(TriggerLog, BadInputIsNamedByFileLineAndColumn) {
  const std::string h = std::string(kTriggerLogHeader) + "\n";
  const auto error = [](const fs::path& f) {
    auto r = read_trigger_log(f);
    return r ? std::string("accepted") : r.error().message;
  };
  const struct {
    std::string body, want;
  } cases[] = {
      {"seq,host_ns\n0,1\n", "bad.csv:1: header must be 'seq,host_ns,uncertainty_ns,device_ns,source,quality'"},
      {h + "0,100,0,-1,gpio\n", "bad.csv:2: 5 columns, a trigger log line has 6"},
      {h + "0,100,0,-1,gpio,scheduled,x\n", "bad.csv:2: more than 6 columns"},
      {h + "0,100,0,-1,gpio,scheduled\n1,1x0,0,-1,gpio,scheduled\n", "bad.csv:3: column host_ns: '1x0' is not an integer"},
      {h + "0,100,-5,-1,gpio,scheduled\n", "bad.csv:2: column uncertainty_ns: -5 must be >= 0"},
      {h + "0,100,0,-2,gpio,scheduled\n", "bad.csv:2: column device_ns: -2 must be >= -1"},
      {h + "0,100,0,-1,laser,scheduled\n", "bad.csv:2: column source: 'laser' is not one of"},
      {h + "0,100,0,-1,gpio,guessed\n", "bad.csv:2: column quality: 'guessed' is not one of"},
      {h + "4,100,0,-1,gpio,scheduled\n4,200,0,-1,gpio,scheduled\n", "bad.csv:3: seq 4 is not above the previous line's 4"},
      {h + "4,100,0,-1,gpio,scheduled\n5,100,0,-1,gpio,scheduled\n", "bad.csv:3: host_ns 100 is not after the previous line's 100"},
      {h, "bad.csv: no events after the header"},
      {"", "bad.csv: empty file"},
  };
  for (const auto& c : cases) {
    const std::string message = error(write("bad.csv", c.body));
    EXPECT_NE(message.find(c.want), std::string::npos) << "got: " << message << "\nwanted: " << c.want;
  }
  EXPECT_NE(error("/nonexistent/log.csv").find("/nonexistent/log.csv: cannot open"), std::string::npos);
}

TEST(TriggerLog, ShippedLogsParse) {
  std::size_t logs = 0;
  for (const auto& entry : fs::directory_iterator(kLogs)) {
    if (entry.path().extension() != ".csv") continue;
    ++logs;
    auto r = read_trigger_log(entry.path());
    ASSERT_TRUE(r.has_value()) << r.error().message;
    EXPECT_GE(r->size(), 100u) << entry.path();
  }
  EXPECT_GE(logs, 4u);
}

}  // namespace
}  // namespace dartcatch::trigger
