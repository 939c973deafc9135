// The run configuration file: defaults, overrides, every class of error (with file, line and
// key), the round trip through format_run_config, and the shipped example and documentation
// kept complete.
#include "dartcatch/tools/run_config.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

#include "dartcatch/drivers/yaml_subset.hpp"
#include "source_tree.hpp"

namespace dartcatch::tools {
namespace {

namespace fs = std::filesystem;

const fs::path kSourceRoot = dartcatch::test::source_root();

class RunConfigFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("dartcatch_run_config_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }

  fs::path write(const std::string& text) {
    const fs::path file = dir_ / "run.yaml";
    std::ofstream(file) << text;
    return file;
  }

  // The error of loading TEXT; fails the test when it loads.
  std::string error_of(const std::string& text) {
    const fs::path file = write(text);
    auto loaded = load_run_config(file);
    EXPECT_FALSE(loaded.has_value()) << "loaded:\n" << text;
    return loaded ? std::string() : loaded.error().message;
  }

  std::string where(int line) const { return (dir_ / "run.yaml").string() + ":" + std::to_string(line) + ": "; }

  fs::path dir_;
};

std::string read_source(const fs::path& relative) {
  std::ifstream in(kSourceRoot / relative);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

TEST(RunConfigDefaults, AreValid) {
  const RunConfig config;
  const auto valid = validate_run_config(config);
  EXPECT_TRUE(valid.has_value()) << valid.error().message;
  EXPECT_EQ(config.cameras, "sim");
  EXPECT_EQ(config.sim.scene.fps, 100.0);
}

TEST_F(RunConfigFile, EmptyFileGivesTheDefaults) {
  auto loaded = load_run_config(write("# nothing but a comment\n"));
  ASSERT_TRUE(loaded.has_value()) << loaded.error().message;
  EXPECT_EQ(format_run_config(*loaded), format_run_config(RunConfig{}));
}

TEST_F(RunConfigFile, MissingFileIsNamed) {
  const fs::path file = dir_ / "absent.yaml";
  auto loaded = load_run_config(file);
  ASSERT_FALSE(loaded.has_value());
  EXPECT_EQ(loaded.error().message, file.string() + ": configuration file not found");
}

TEST_F(RunConfigFile, KeysOverrideTheirFields) {
  auto loaded = load_run_config(write(
      "duration_s: 60\n"
      "sim:\n"
      "  fps: 250\n"
      "  seed: 42\n"
      "  link_bits_per_s: 1.25e8\n"
      "robot:\n"
      "  max_accel_g: 3\n"
      "  return_after_ms: 150.5\n"
      "  thread:\n"
      "    priority: 20\n"
      "    cpus: [1]\n"
      "detector:\n"
      "  implementation: scalar\n"
      "  workers: 3\n"
      "  cpus: [0, 1]\n"
      "  worker2_cpus: [1]\n"
      "  hue_min_deg: 190\n"
      "  position: tie_centroid\n"
      "tracker:\n"
      "  volume_min: [-1, -1.25, 0]   # a comment after a flow sequence\n"
      "  max_silence_ms: 80\n"
      "roi:\n"
      "  enabled: false\n"
      "  width: 96\n"
      "pairing:\n"
      "  max_wait_ms: 2.5\n"
      "shm:\n"
      "  prefix: \"/dc-test\"\n"));
  ASSERT_TRUE(loaded.has_value()) << loaded.error().message;
  const RunConfig& c = *loaded;
  EXPECT_EQ(c.duration_s, 60.0);
  EXPECT_EQ(c.sim.scene.fps, 250.0);
  EXPECT_EQ(c.sim.scene.seed, 42u);
  EXPECT_EQ(c.sim.link_bits_per_s, 1.25e8);
  EXPECT_DOUBLE_EQ(c.robot.max_accel_mps2, 3.0 * sim::kGravity);
  EXPECT_EQ(c.robot.return_after_ns, 150'500'000);
  EXPECT_EQ(c.robot_thread.priority, 20);
  EXPECT_EQ(c.robot_thread.cpus, std::vector<int>{1});
  EXPECT_EQ(c.pipeline.detector_implementation, rt::DetectorImplementation::scalar);
  EXPECT_EQ(c.pipeline.detector_workers, 3);
  EXPECT_EQ(c.pipeline.detector_thread.cpus, (std::vector<int>{0, 1}));
  ASSERT_EQ(c.pipeline.worker_cpus.size(), 3u);
  EXPECT_TRUE(c.pipeline.worker_cpus[0].empty());
  EXPECT_TRUE(c.pipeline.worker_cpus[1].empty());
  EXPECT_EQ(c.pipeline.worker_cpus[2], std::vector<int>{1});
  EXPECT_EQ(c.pipeline.detector.hue_min_deg, 190);
  EXPECT_EQ(c.pipeline.detector.position, rt::CandidatePosition::tie_centroid);
  EXPECT_EQ(c.pipeline.stereo.volume_min, Eigen::Vector3d(-1.0, -1.25, 0.0));
  EXPECT_EQ(c.pipeline.stereo.tracker.max_silence_ns, 80'000'000);
  EXPECT_FALSE(c.pipeline.roi.enabled);
  EXPECT_EQ(c.pipeline.roi.width, 96);
  EXPECT_EQ(c.pipeline.roi.height, 128);  // untouched: default
  EXPECT_EQ(c.pipeline.pairing.max_wait_ns, 2'500'000);
  EXPECT_EQ(c.pipeline.shm_prefix, "/dc-test");
  EXPECT_EQ(c.pipeline.capture.priority, 80);  // untouched: default
}

TEST_F(RunConfigFile, UnknownKeyInASectionNamesFileLineKeyAndTheKnownOnes) {
  const std::string error = error_of("sim:\n  fps: 100\n  fpss: 200\n");
  EXPECT_EQ(error.rfind(where(3) + "unknown key 'sim.fpss' (known: seed, fps, throws,", 0), 0u) << error;
  EXPECT_NE(error.find("link_bits_per_s, trigger_log, sensor_thread)"), std::string::npos) << error;
}

TEST_F(RunConfigFile, UnknownSectionIsAnUnknownKey) {
  const std::string error = error_of("# header\ncameras: sim\nsimm:\n  fps: 100\n");
  EXPECT_EQ(error.rfind(where(3) + "unknown key 'simm' (known: cameras, setpoints,", 0), 0u) << error;
}

TEST_F(RunConfigFile, UnknownKeyInANestedSection) {
  const std::string error = error_of("robot:\n  thread:\n    prio: 3\n");
  EXPECT_EQ(error, where(3) + "unknown key 'robot.thread.prio' (known: priority, cpus)");
}

TEST_F(RunConfigFile, DottedKeysAreNotAShortcut) {
  const std::string error = error_of("sim.fps: 100\n");
  EXPECT_EQ(error.rfind(where(1) + "unknown key 'sim.fps'", 0), 0u) << error;
}

TEST_F(RunConfigFile, WrongTypesNameFileLineKeyAndValue) {
  EXPECT_EQ(error_of("sim:\n  fps: fast\n"), where(2) + "sim.fps: expected a number, got 'fast'");
  EXPECT_EQ(error_of("sim:\n  fps: \"100\"\n"), where(2) + "sim.fps: expected a number, got '100'");
  EXPECT_EQ(error_of("detector:\n  workers: 2.5\n"), where(2) + "detector.workers: expected an integer, got '2.5'");
  EXPECT_EQ(error_of("roi:\n  enabled: maybe\n"), where(2) + "roi.enabled: expected true or false, got 'maybe'");
  EXPECT_EQ(error_of("capture:\n  cpus: 3\n"),
            where(2) + "capture.cpus: expected a list of CPU numbers like [0, 1], got '3'");
  EXPECT_EQ(error_of("capture:\n  cpus: [0, x]\n"),
            where(2) + "capture.cpus: expected a list of CPU numbers like [0, 1], got 'x'");
  EXPECT_EQ(error_of("tracker:\n  volume_min: [1, 2]\n"),
            where(2) + "tracker.volume_min: expected three numbers [x, y, z], got a sequence");
  EXPECT_EQ(error_of("\n\nduration_s:\n  minutes: 3\n"), where(3) + "duration_s: expected a number, got a mapping");
  EXPECT_EQ(error_of("sim: 5\n"), where(1) + "sim: expected a section (keys indented below it), got '5'");
  const std::string implementation = error_of("detector:\n  implementation: fastest\n");
  EXPECT_EQ(implementation.rfind(where(2) + "detector.implementation: expected one of best|", 0), 0u) << implementation;
  EXPECT_NE(implementation.find("got 'fastest'"), std::string::npos) << implementation;
}

struct RangeCase {
  std::string text;     // the file
  int line;             // where the error is
  std::string message;  // after "FILE:LINE: "
};

class RunConfigRange : public RunConfigFile, public ::testing::WithParamInterface<RangeCase> {};

TEST_P(RunConfigRange, OutOfRangeNamesFileLineKeyAndRange) {
  const RangeCase& c = GetParam();
  EXPECT_EQ(error_of(c.text), where(c.line) + c.message);
}

INSTANTIATE_TEST_SUITE_P(
    Keys, RunConfigRange,
    ::testing::Values(
        RangeCase{"sim:\n  fps: 5000\n", 2, "sim.fps: must be 1..2000, got 5000"},
        RangeCase{"sim:\n  fps: 0.5\n", 2, "sim.fps: must be 1..2000, got 0.5"},
        RangeCase{"sim:\n  drop_probability: 1.5\n", 2, "sim.drop_probability: must be 0..1, got 1.5"},
        RangeCase{"sim:\n  speed_min: 0\n", 2, "sim.speed_min: must be > 0 and <= 30, got 0"},
        RangeCase{"detector:\n  workers: 17\n", 2, "detector.workers: must be 1..16, got 17"},
        RangeCase{"detector:\n  workers: 99999999999999999999\n", 2,
                  "detector.workers: must be 1..16, got 99999999999999999999"},
        RangeCase{"capture:\n  priority: 100\n", 2, "capture.priority: must be 0..99, got 100"},
        RangeCase{"robot:\n  thread:\n    priority: -1\n", 3, "robot.thread.priority: must be 0..99, got -1"},
        RangeCase{"tracker:\n  cpus: [0, -1]\n", 2, "tracker.cpus: CPU -1 must be 0..1023"},
        RangeCase{"detector:\n  worker3_cpus: [2048]\n", 2, "detector.worker3_cpus: CPU 2048 must be 0..1023"},
        RangeCase{"roi:\n  width: 101\n", 2, "roi.width: must be even and 16..4096, got 101"},
        RangeCase{"roi:\n  height: 8\n", 2, "roi.height: must be 16..4096, got 8"},
        RangeCase{"shm:\n  pool_slots: 2\n", 2, "shm.pool_slots: must be 4..1024, got 2"},
        RangeCase{"shm:\n  prefix: dartcatch\n", 2,
                  "shm.prefix: must be '/' followed by 1..199 characters without '/', got 'dartcatch'"},
        RangeCase{"pairing:\n  max_wait_ms: -1\n", 2, "pairing.max_wait_ms: must be 0..1000, got -1"},
        RangeCase{"robot:\n  max_accel_g: 0\n", 2, "robot.max_accel_g: must be > 0 and <= 100, got 0"},
        RangeCase{"setpoints: bus\n", 1,
                  "setpoints: must be \"sim-robot\" (the in-process simulated robot) or \"can\" (the CAN bus, "
                  "section can:); got 'bus'"},
        RangeCase{"can:\n  setpoint_id: 0x800\n", 2,
                  "can.setpoint_id: must be an 11-bit identifier 0x000..0x7FF, got 0x800"},
        RangeCase{"can:\n  interface: a/b\n", 2,
                  "can.interface: must be an interface name of 1..15 characters without '/' or blanks, got 'a/b'"},
        RangeCase{"can:\n  heartbeat_hz: 0\n", 2, "can.heartbeat_hz: must be 0.1..1000, got 0"},
        RangeCase{"can:\n  heartbeat_id: 288\n", 2, "can.heartbeat_id (0x120) must differ from can.setpoint_id"},
        // Keys no single value shows wrong: the line is the first involved key the file sets.
        RangeCase{"sim:\n  speed_max: 6\n  speed_min: 7\n", 3, "sim.speed_min (7) must not exceed sim.speed_max (6)"},
        RangeCase{"sim:\n  speed_max: 4\n", 2, "sim.speed_min (5) must not exceed sim.speed_max (4)"},
        RangeCase{"detector:\n  worker2_cpus: [1]\n", 2,
                  "detector.worker2_cpus: there is no such worker (detector.workers is 2; workers count from 0)"},
        RangeCase{"sim:\n  fps: 1000\n  exposure_ns: 1000000\n", 3,
                  "sim.exposure_ns (1000000) must be shorter than the frame period at sim.fps 1000 (1000000 ns)"},
        RangeCase{"trigger:\n  source: laser\n", 2, "trigger.source: must be one of sim, gpio, usb; got 'laser'"},
        RangeCase{"trigger:\n  usb:\n    vid_pid: 1209\n", 3, "trigger.usb.vid_pid: must be VID:PID in hex (1209:0001), got '1209'"},
        RangeCase{"trigger:\n  source: gpio\n", 2,
                  "trigger.source gpio needs cameras: aravis (real cameras on the hardware line); cameras: sim expose on the simulated line (trigger.source: sim)"},
        RangeCase{"cameras: aravis\ntrigger:\n  source: gpio\n  gpio:\n    chip: gpiochip0\n", 5,
                  "trigger.source gpio needs trigger.gpio.chip and trigger.gpio.output_line (dartcatch trigger list shows them)"}));

TEST_F(RunConfigFile, UnknownCameraBackendNamesTheThreeThereAre) {
  const std::string error = error_of("cameras: usb\n");
  EXPECT_EQ(error.rfind(where(1) + "cameras: must be \"sim\"", 0), 0u) << error;
  EXPECT_NE(error.find("\"aravis\""), std::string::npos) << error;
  EXPECT_NE(error.find("\"aravis-fake\""), std::string::npos) << error;
  EXPECT_NE(error.find("got 'usb'"), std::string::npos) << error;
}

TEST_F(RunConfigFile, AravisKeysOverrideTheirFields) {
  auto loaded = load_run_config(write(
      "cameras: aravis\n"
      "aravis:\n"
      "  camera0: \"192.168.10.11\"\n"
      "  camera1: \"S1234\"\n"
      "  pixel_format: \"BayerGB8\"\n"
      "  exposure_us: 250\n"
      "  gain: 3.5\n"
      "  packet_size: 9000\n"
      "  frame_rate: 200\n"
      "  trigger_source: \"Software\"\n"
      "  trigger_activation: \"\"\n"
      "  clock: \"host_realtime\"\n"
      "  frame_retention_ms: 12.5\n"
      "  stream_thread:\n"
      "    priority: 70\n"
      "    cpus: [1]\n"));
  ASSERT_TRUE(loaded.has_value()) << loaded.error().message;
  const AravisRunConfig& a = loaded->aravis;
  EXPECT_EQ(loaded->cameras, "aravis");
  EXPECT_EQ(a.camera0, "192.168.10.11");
  EXPECT_EQ(a.camera1, "S1234");
  EXPECT_EQ(a.pixel_format, "BayerGB8");
  EXPECT_EQ(a.exposure_us, 250.0);
  EXPECT_EQ(a.gain, 3.5);
  EXPECT_EQ(a.packet_size, 9000);
  EXPECT_EQ(a.frame_rate, 200.0);
  EXPECT_EQ(a.trigger_source, "Software");
  EXPECT_EQ(a.trigger_activation, "");
  EXPECT_EQ(a.clock, "host_realtime");
  EXPECT_EQ(a.frame_retention_ns, 12'500'000);
  EXPECT_EQ(a.stream_thread.priority, 70);
  EXPECT_EQ(a.stream_thread.cpus, std::vector<int>{1});
  EXPECT_EQ(a.socket_buffer_bytes, 4 << 20);  // untouched: default
}

TEST_F(RunConfigFile, AravisValuesOutOfRangeNameTheKey) {
  EXPECT_EQ(error_of("aravis:\n  pixel_format: \"Mono8\"\n"),
            where(2) + "aravis.pixel_format: must be one of BayerRG8, BayerGR8, BayerGB8, BayerBG8; got 'Mono8'");
  EXPECT_EQ(error_of("aravis:\n  clock: \"ptp\"\n"), where(2) + "aravis.clock: must be one of own, host_realtime; got 'ptp'");
  EXPECT_EQ(error_of("aravis:\n  camera1: \"\"\n"),
            where(2) + "aravis.camera1: must name the camera (device id, serial number or IP address; `dartcatch "
                       "cameras` lists them)");
  EXPECT_EQ(error_of("aravis:\n  packet_size: 70000\n"), where(2) + "aravis.packet_size: must be 0..65535, got 70000");
  EXPECT_EQ(error_of("aravis:\n  exposure_us: 0\n"), where(2) + "aravis.exposure_us: must be > 0 and <= 10000000, got 0");
  const std::string e = error_of("aravis:\n  trigger_source: \"Line 0\"\n");
  EXPECT_EQ(e.rfind(where(2) + "aravis.trigger_source: must be a GenICam enumeration entry", 0), 0u) << e;
}

TEST_F(RunConfigFile, SyntaxErrorsOfTheSubsetNameTheLine) {
  const std::string error = error_of("sim:\n  fps: 100\n\tseed: 1\n");
  EXPECT_EQ(error, where(3) + "tab in indentation");
}

TEST(RunConfigValidate, ChecksAConfigurationHoweverItWasMade) {
  RunConfig config;
  config.pipeline.detector_workers = 0;
  auto valid = validate_run_config(config);
  ASSERT_FALSE(valid.has_value());
  EXPECT_EQ(valid.error().message, "detector.workers: must be 1..16, got 0");

  config = RunConfig{};
  config.pipeline.worker_cpus = {{0}, {1}, {2}};  // three lists for two workers
  valid = validate_run_config(config);
  ASSERT_FALSE(valid.has_value());
  EXPECT_EQ(valid.error().message.rfind("detector.worker2_cpus: there is no such worker", 0), 0u)
      << valid.error().message;

  config = RunConfig{};
  config.pipeline.roi.width = 130 + 1;
  valid = validate_run_config(config);
  ASSERT_FALSE(valid.has_value());
  EXPECT_EQ(valid.error().message, "roi.width: must be even and 16..4096, got 131");

  config = RunConfig{};
  config.robot.max_accel_mps2 = -1.0;
  valid = validate_run_config(config);
  ASSERT_FALSE(valid.has_value());
  EXPECT_EQ(valid.error().message.rfind("robot.max_accel_g: must be > 0", 0), 0u) << valid.error().message;

  config = RunConfig{};
  config.pipeline.stereo.volume_max.z() = -5.0;
  valid = validate_run_config(config);
  ASSERT_FALSE(valid.has_value());
  EXPECT_EQ(valid.error().message.rfind("tracker.volume_min must be below tracker.volume_max", 0), 0u)
      << valid.error().message;
}

// A configuration away from the defaults in every section, with values that have no short
// decimal form, survives format -> load unchanged.
TEST_F(RunConfigFile, FormatLoadsBackToEqualValues) {
  RunConfig config;
  config.duration_s = 12.5;
  config.status_interval_s = 0.1 + 0.2;
  config.sim.scene.seed = 1234567890123ull;
  config.sim.scene.fps = 333.3;
  config.sim.scene.throws = 7;
  config.sim.scene.speed_min = 1.0 / 3.0;
  config.sim.late_probability = 0.05;
  config.sim.late_ns = 12'345'678;
  config.sim.scene.trigger_jitter_ns = 1234.5;
  config.sim.link_bits_per_s = 123456789.0;
  config.robot.max_accel_mps2 = 7.3;  // not a round number of g
  config.robot.return_after_ns = 123'456'789;
  config.robot_thread = {"dc-robot", 5, {0, 1}};
  config.pipeline.detector_implementation = rt::DetectorImplementation::reference;
  config.pipeline.detector_workers = 4;
  config.pipeline.worker_cpus = {{1}, {}, {0, 1}};
  config.pipeline.detector.value_max = 400;
  config.pipeline.detector.position = rt::CandidatePosition::tie_centroid;
  config.pipeline.stereo.volume_min = Eigen::Vector3d(-0.7, -1.0 / 7.0, 0.0);
  config.pipeline.stereo.tracker.max_silence_ns = 77'777'777;
  config.pipeline.stereo.tracker.accel_noise_q = 0.017;
  config.pipeline.tracker.cpus = {1};
  config.pipeline.capture.priority = 0;
  config.pipeline.roi = {false, 64, 48, 2.5, 4.0, 5};
  config.pipeline.pairing.max_wait_ns = 1'234'567;
  config.pipeline.pool_slots = 32;
  config.setpoints = "can";
  config.can.interface = "vcan3";
  config.can.fd = true;
  config.can.ids.robot_status = 0x7FF;
  config.can.resend_ns = 250'000;
  config.can_thread.priority = 60;
  config.pipeline.shm_prefix = "/dc \"quoted\"";
  config.cameras = "aravis-fake";
  config.aravis.camera1 = "Aravis-Fake-\"DC1\"";
  config.aravis.exposure_us = 1.0 / 3.0;
  config.aravis.frame_retention_ns = 7'654'321;
  config.aravis.stream_thread = {"arv-stream", 60, {0}};
  ASSERT_TRUE(validate_run_config(config).has_value()) << validate_run_config(config).error().message;

  const std::string text = format_run_config(config);
  auto loaded = load_run_config(write(text));
  ASSERT_TRUE(loaded.has_value()) << loaded.error().message << "\n" << text;
  const RunConfig& back = *loaded;
  EXPECT_EQ(format_run_config(back), text);
  EXPECT_EQ(back.status_interval_s, config.status_interval_s);
  EXPECT_EQ(back.sim.scene.seed, config.sim.scene.seed);
  EXPECT_EQ(back.sim.scene.fps, config.sim.scene.fps);
  EXPECT_EQ(back.sim.scene.speed_min, config.sim.scene.speed_min);
  EXPECT_EQ(back.robot.max_accel_mps2, config.robot.max_accel_mps2);
  EXPECT_EQ(back.robot.return_after_ns, config.robot.return_after_ns);
  EXPECT_EQ(back.robot_thread.cpus, config.robot_thread.cpus);
  EXPECT_EQ(back.pipeline.detector_implementation, config.pipeline.detector_implementation);
  EXPECT_EQ(back.pipeline.worker_cpus, config.pipeline.worker_cpus);
  EXPECT_EQ(back.pipeline.stereo.volume_min, config.pipeline.stereo.volume_min);
  EXPECT_EQ(back.pipeline.stereo.tracker.max_silence_ns, config.pipeline.stereo.tracker.max_silence_ns);
  EXPECT_EQ(back.pipeline.roi.height, 48);
  EXPECT_EQ(back.pipeline.roi.lost_after_frames, 5);
  EXPECT_EQ(back.pipeline.pairing.max_wait_ns, config.pipeline.pairing.max_wait_ns);
  EXPECT_EQ(back.pipeline.pool_slots, 32u);
  EXPECT_EQ(back.pipeline.shm_prefix, config.pipeline.shm_prefix);
  EXPECT_EQ(back.cameras, "aravis-fake");
  EXPECT_EQ(back.aravis.camera1, config.aravis.camera1);
  EXPECT_EQ(back.aravis.exposure_us, config.aravis.exposure_us);
  EXPECT_EQ(back.aravis.frame_retention_ns, config.aravis.frame_retention_ns);
  EXPECT_EQ(back.aravis.stream_thread.cpus, config.aravis.stream_thread.cpus);
  EXPECT_EQ(back.setpoints, "can");
  EXPECT_EQ(back.can.interface, "vcan3");
  EXPECT_TRUE(back.can.fd);
  EXPECT_EQ(back.can.ids.robot_status, 0x7FFU);
  EXPECT_EQ(back.can.resend_ns, 250'000);
  EXPECT_EQ(back.can_thread.priority, 60);
  // And the text differs from the defaults' (the comparison above is not vacuous).
  EXPECT_NE(text, format_run_config(RunConfig{}));
}

// Dotted names of every key a YAML file sets.
void collect_keys(const YamlNode& mapping, const std::string& prefix, std::set<std::string>& out) {
  for (const YamlNode& child : mapping.children) {
    const std::string name = prefix.empty() ? child.key : prefix + "." + child.key;
    if (child.kind == YamlNode::Kind::mapping) {
      collect_keys(child, name, out);
    } else {
      out.insert(name);
    }
  }
}

bool is_worker_key(const std::string& key) { return key.rfind("detector.worker", 0) == 0 && key != "detector.workers"; }

TEST(RunConfigExample, DeployFileLoadsToTheDefaultsAndSetsEveryKey) {
  const fs::path file = kSourceRoot / "deploy" / "dartcatch.yaml";
  auto loaded = load_run_config(file);
  ASSERT_TRUE(loaded.has_value()) << loaded.error().message;
  EXPECT_EQ(format_run_config(*loaded), format_run_config(RunConfig{}));

  auto root = parse_yaml_subset(read_source("deploy/dartcatch.yaml"), file);
  ASSERT_TRUE(root.has_value()) << root.error().message;
  std::set<std::string> in_file;
  collect_keys(*root, "", in_file);
  for (const std::string& key : run_config_keys()) {
    // Per-worker CPU lists default to none; the file shows them commented out.
    if (is_worker_key(key)) continue;
    EXPECT_TRUE(in_file.contains(key)) << key << " missing from deploy/dartcatch.yaml";
  }
  EXPECT_EQ(in_file.size(), run_config_keys().size() - 16);
}

TEST(RunConfigExample, DocumentationNamesEveryKey) {
  const std::string doc = read_source("docs/configuration.md");
  ASSERT_FALSE(doc.empty());
  for (const std::string& key : run_config_keys()) {
    const std::string shown = is_worker_key(key) ? std::string("detector.worker<N>_cpus") : key;
    EXPECT_NE(doc.find("`" + shown + "`"), std::string::npos) << shown << " missing from docs/configuration.md";
  }
}

}  // namespace
}  // namespace dartcatch::tools
