// The Aravis backend against Aravis's GigE Vision simulator over loopback (tests/support/
// gige_test_cell.hpp): real discovery-free opening by address, GVCP configuration, GVSP
// streaming into our own memory, ROI, packet loss, a camera that goes away and comes back,
// and the errors for a wrong id, a missing feature and an out-of-range value.
#include <gtest/gtest.h>

#include <atomic>
#include <fstream>
#include <map>
#include <mutex>
#include <set>
#include <thread>

#include "dartcatch/drivers/aravis/camera_survey.hpp"
#include "gige_test_cell.hpp"

namespace dartcatch::test {
namespace {

const auto* const kNetwork = ::testing::AddGlobalTestEnvironment(new PrivateNetwork);

using aravis::AravisCamera;

std::unique_ptr<AravisCamera> open_camera(const aravis::AravisCameraConfig& config) {
  auto opened = AravisCamera::open(config);
  EXPECT_TRUE(opened.has_value()) << opened.error().message;
  return opened ? std::move(*opened) : nullptr;
}

struct Tally {
  int frames = 0, complete = 0, incomplete = 0, bit_exact = 0;
  std::int64_t last_seq = -1;
  bool seq_increasing = true;
  std::int64_t first_repeat = -1;  // for the message
  std::set<std::int64_t> seqs;
};

// What the simulator rendered, looked up by trigger sequence (refreshed when a frame is newer).
class RenderedLog {
 public:
  explicit RenderedLog(const aravis::FakeGigeCamera& fake) : fake_(fake) {}
  // True when the simulator rendered exactly these pixels for this trigger and window.
  bool matches(std::int64_t seq, const SensorWindow& w, std::uint64_t hash) {
    for (int attempt = 0; attempt < 2; ++attempt) {
      const auto [lo, hi] = by_seq_.equal_range(seq);
      for (auto it = lo; it != hi; ++it) {
        const aravis::RenderedFrame& r = it->second;
        if (r.x == w.x && r.y == w.y && r.width == w.width && r.height == w.height && r.pixel_hash == hash) return true;
      }
      by_seq_.clear();
      for (const auto& r : fake_.rendered_log()) by_seq_.emplace(r.sequence, r);
    }
    return false;
  }

 private:
  const aravis::FakeGigeCamera& fake_;
  std::multimap<std::int64_t, aravis::RenderedFrame> by_seq_;
};

// Takes frames for up to `timeout_ns` or until `want` complete ones; checks every complete one
// at the slot's own address against what the simulator rendered for the trigger the driver
// named (content and sequence at once), and gives the buffer back.
Tally stream(GigeTestCell& cell, int camera_index, AravisCamera& cam, TestPool& pool, int want, std::int64_t timeout_ns,
             const std::function<void(const camera::CapturedFrame&)>& each = {}) {
  const ConsumerPriority priority;  // the pipeline's threads are real-time too
  Tally t;
  RenderedLog log(*cell.fakes[static_cast<std::size_t>(camera_index)]);
  const std::int64_t end = mono_ns() + timeout_ns;
  while (t.complete < want && mono_ns() < end) {
    auto f = cam.wait_frame(50'000'000);
    if (!f) continue;
    ++t.frames;
    EXPECT_LT(f->buffer_id, pool.slots());
    if (f->status == camera::FrameStatus::complete) {
      if (f->trigger_sequence <= t.last_seq && t.seq_increasing) {
        t.seq_increasing = false;
        t.first_repeat = f->trigger_sequence;
      }
      t.last_seq = f->trigger_sequence;
    }
    t.seqs.insert(f->trigger_sequence);
    EXPECT_EQ(f->trigger_ns, cell.clock->trigger_ns(f->trigger_sequence));
    if (f->status == camera::FrameStatus::complete) {
      ++t.complete;
      EXPECT_EQ(f->bytes, static_cast<std::uint32_t>(f->window.width * f->window.height));
      const std::uint64_t hash = aravis::pixel_hash(pool.slot(f->buffer_id), f->bytes);
      const bool ok = log.matches(f->trigger_sequence, f->window, hash);
      if (ok) {
        ++t.bit_exact;
        // ... and it is what the simulated camera renders for that trigger.
        if (t.bit_exact % 50 == 1) {
          const BayerImage want_image = cell.expected(camera_index, f->trigger_sequence, f->window);
          EXPECT_EQ(aravis::pixel_hash(want_image.pixels.data(), want_image.pixels.size()), hash);
        }
      }
      if (t.frames > 40 && cam.health().timestamps_locked) {
        // The exposure start mapped from the camera's clock is the one rendered.
        const std::int64_t start = sim::exposure_start_ns(cell.scene, camera_index,
                                                          sim::TriggerEvent{f->trigger_sequence, f->trigger_ns});
        EXPECT_NEAR(static_cast<double>(f->exposure_start_ns), static_cast<double>(start), 1e6);
      }
    } else {
      ++t.incomplete;
    }
    if (each) each(*f);
    EXPECT_TRUE(cam.queue_buffer(pool.buffer(f->buffer_id)));
  }
  return t;
}

void give_all(AravisCamera& cam, TestPool& pool) {
  for (std::uint32_t id = 0; id < pool.slots(); ++id) ASSERT_TRUE(cam.queue_buffer(pool.buffer(id)));
}

TEST(AravisCamera, StreamsFiveHundredBitExactFramesPerCameraFromBothSimulators) {
  GigeTestCell cell(100.0);
  cell.start_fakes();
  auto cam0 = open_camera(cell.camera_config(0));
  auto cam1 = open_camera(cell.camera_config(1));
  ASSERT_TRUE(cam0 && cam1);
  EXPECT_EQ(cam0->info().sensor_width, cell.scene.width);
  const std::size_t bytes = static_cast<std::size_t>(cell.scene.width) * cell.scene.height;
  TestPool pool0(16, bytes), pool1(16, bytes);
  give_all(*cam0, pool0);
  give_all(*cam1, pool1);
  ASSERT_TRUE(cam0->start().has_value());
  ASSERT_TRUE(cam1->start().has_value());
  Tally t1;
  std::thread other([&] { t1 = stream(cell, 1, *cam1, pool1, 500, 30'000'000'000); });
  const Tally t0 = stream(cell, 0, *cam0, pool0, 500, 30'000'000'000);
  other.join();
  cam0->stop();
  cam1->stop();
  for (const Tally* t : std::initializer_list<const Tally*>{&t0, &t1}) {
    EXPECT_GE(t->complete, 500);
    EXPECT_EQ(t->bit_exact, t->complete);
    EXPECT_TRUE(t->seq_increasing) << "sequence " << t->first_repeat << " came after a later one or again";
  }
  // The same triggers on both cameras: what the pipeline pairs by. Counted where both were
  // streaming (each simulator notices AcquisitionStart up to 100 ms late, on its own).
  ASSERT_FALSE(t0.seqs.empty() || t1.seqs.empty());
  const std::int64_t from = std::max(*t0.seqs.begin(), *t1.seqs.begin());
  const std::int64_t to = std::min(*t0.seqs.rbegin(), *t1.seqs.rbegin());
  std::int64_t common = 0;
  for (const auto s : t0.seqs) common += s >= from && s <= to && t1.seqs.count(s) > 0;
  EXPECT_GE(to - from + 1, 450);
  auto missing = [&](int c, const AravisCamera& cam) {
    const auto n = cam.counters();
    const auto l = cell.fakes[static_cast<std::size_t>(c)]->line_counters();
    return "cam" + std::to_string(c) + ": line pulses " + std::to_string(l.pulses) + ", missed by the simulator " +
           std::to_string(l.overlaps) + ", sensor drops " + std::to_string(n.sensor_drops) + ", underruns " +
           std::to_string(n.underruns) + "; ";
  };
  std::printf("triggers %lld..%lld, on both %lld; %s%s\n", static_cast<long long>(from), static_cast<long long>(to),
              static_cast<long long>(common), missing(0, *cam0).c_str(), missing(1, *cam1).c_str());
  EXPECT_GE(common, (to - from + 1) * 98 / 100)
      << "triggers " << from << ".." << to << "; " << missing(0, *cam0) << missing(1, *cam1);
  EXPECT_TRUE(cam0->health().timestamps_locked);
  // The frames were the cell's trigger line on each simulator's Line0.
  EXPECT_GE(cell.fakes[0]->line_counters().pulses, 500u);
  EXPECT_GE(cell.fakes[1]->line_counters().pulses, 500u);
  // Every slot back, as a frame not yet taken or a buffer never filled: none stranded in Aravis.
  std::size_t returned = 0;
  while (cam0->wait_frame(0)) ++returned;
  const camera::CameraCounters c = cam0->counters();
  EXPECT_EQ(c.frames, static_cast<std::uint64_t>(t0.frames) + returned);
  while (cam0->take_back_buffer()) ++returned;
  EXPECT_EQ(returned, pool0.slots());
}

TEST(AravisCamera, RoiOffsetsMovedBetweenFramesAreReadAndRecorded) {
  GigeTestCell cell(100.0);
  cell.start_fakes();
  auto cam = open_camera(cell.camera_config(0));
  ASSERT_TRUE(cam);
  TestPool pool(16, static_cast<std::size_t>(cell.scene.width) * cell.scene.height);
  give_all(*cam, pool);
  ASSERT_TRUE(cam->start().has_value());
  EXPECT_GE(stream(cell, 0, *cam, pool, 10, 10'000'000'000).complete, 10);

  const std::vector<SensorWindow> windows{{100, 50, 128, 128}, {240, 180, 128, 128}, {500, 340, 128, 128},
                                          {16, 300, 128, 128}};
  for (const SensorWindow& w : windows) {
    ASSERT_TRUE(cam->request_window(w));
    int matching = 0;
    const Tally t = stream(cell, 0, *cam, pool, 40, 10'000'000'000, [&](const camera::CapturedFrame& f) {
      if (f.window == w && f.status == camera::FrameStatus::complete) ++matching;
    });
    EXPECT_GE(matching, 5) << "window " << w.x << "," << w.y;
    EXPECT_EQ(t.bit_exact, t.complete);
  }
  // Past the sensor's edge: moved inside, size kept.
  ASSERT_TRUE(cam->request_window(SensorWindow{600, 450, 128, 128}));
  const SensorWindow inside{cell.scene.width - 128, cell.scene.height - 128, 128, 128};
  int inside_frames = 0;
  stream(cell, 0, *cam, pool, 30, 10'000'000'000, [&](const camera::CapturedFrame& f) { inside_frames += f.window == inside; });
  EXPECT_GE(inside_frames, 5);
  // Back to the full frame (a size change: stop/start).
  ASSERT_TRUE(cam->request_window(SensorWindow{}));
  int full = 0;
  const Tally back = stream(cell, 0, *cam, pool, 30, 10'000'000'000, [&](const camera::CapturedFrame& f) {
    full += f.window == SensorWindow{0, 0, cell.scene.width, cell.scene.height};
  });
  EXPECT_GE(full, 5);
  EXPECT_EQ(back.bit_exact, back.complete);
  EXPECT_GE(cam->counters().window_changes, 6u);
  cam->stop();
}

TEST(AravisCamera, LostPacketsGiveIncompleteFramesCountedAndLaterFramesAreFine) {
  GigeTestCell cell(100.0);
  cell.start_fakes();
  auto config = cell.camera_config(0);
  config.packet_resend = false;  // the simulator does not resend
  config.frame_retention_ns = 15'000'000;
  auto cam = open_camera(config);
  ASSERT_TRUE(cam);
  TestPool pool(16, static_cast<std::size_t>(cell.scene.width) * cell.scene.height);
  give_all(*cam, pool);
  ASSERT_TRUE(cam->start().has_value());
  cell.fakes[0]->set_lost_packet_ratio(0.01);  // ~40 packets a frame: most frames lose one
  const Tally lossy = stream(cell, 0, *cam, pool, 1000, 3'000'000'000);
  EXPECT_GT(lossy.incomplete, 20);
  EXPECT_EQ(lossy.bit_exact, lossy.complete);  // what is called complete is complete
  const camera::CameraCounters c = cam->counters();
  EXPECT_EQ(c.incomplete, static_cast<std::uint64_t>(lossy.incomplete));
  const aravis::AravisHealth h = cam->health();
  EXPECT_EQ(h.status_missing_packets + h.status_timeout + h.status_other + h.unplaced, c.incomplete);
  // The stream statistics are live (the pipeline copies them into the shm counters while
  // streaming), not only summed when a stream closes.
  EXPECT_GT(c.missing_packets, 0u);
  EXPECT_EQ(c.incomplete_missing_packets, h.status_missing_packets);
  EXPECT_EQ(c.incomplete_timeouts, h.status_timeout);
  EXPECT_LE(c.incomplete_missing_packets + c.incomplete_timeouts, c.incomplete);
  cell.fakes[0]->set_lost_packet_ratio(0.0);
  const Tally clean = stream(cell, 0, *cam, pool, 100, 10'000'000'000);
  EXPECT_GE(clean.complete, 100);
  EXPECT_EQ(clean.bit_exact, clean.complete);
  cam->stop();
  EXPECT_GE(cam->health().missing_packets, c.missing_packets);
  EXPECT_EQ(cam->counters().missing_packets, cam->health().missing_packets);
}

TEST(AravisCamera, SimulatorStoppedAndRestartedIsReportedReconnectedAndStreamsAgain) {
  GigeTestCell cell(100.0);
  cell.start_fakes();
  std::mutex events_mutex;
  std::vector<std::string> events;
  auto config = cell.camera_config(0);
  config.on_event = [&](const std::string& e) {
    const std::lock_guard lock(events_mutex);
    events.push_back(e);
  };
  auto cam = open_camera(config);
  ASSERT_TRUE(cam);
  TestPool pool(16, static_cast<std::size_t>(cell.scene.width) * cell.scene.height);
  give_all(*cam, pool);
  ASSERT_TRUE(cam->start().has_value());
  EXPECT_GE(stream(cell, 0, *cam, pool, 50, 10'000'000'000).complete, 50);

  cell.fakes[0]->stop();
  const std::int64_t give_up = mono_ns() + 20'000'000'000;
  while (cam->health().control_lost == 0 && mono_ns() < give_up) stream(cell, 0, *cam, pool, 1, 100'000'000);
  EXPECT_EQ(cam->health().control_lost, 1u);
  EXPECT_FALSE(cam->health().connected);

  cell.fakes[0]->start();
  while (cam->health().reconnects == 0 && mono_ns() < give_up + 10'000'000'000) stream(cell, 0, *cam, pool, 1, 100'000'000);
  EXPECT_EQ(cam->health().reconnects, 1u);
  const Tally after = stream(cell, 0, *cam, pool, 50, 10'000'000'000);
  EXPECT_GE(after.complete, 50);
  EXPECT_EQ(after.bit_exact, after.complete);
  cam->stop();
  const std::lock_guard lock(events_mutex);
  bool said_lost = false, said_back = false;
  for (const auto& e : events) {
    said_lost = said_lost || (e.find("cam0") != std::string::npos && e.find("control lost") != std::string::npos);
    said_back = said_back || e.find("reconnected") != std::string::npos;
  }
  EXPECT_TRUE(said_lost);
  EXPECT_TRUE(said_back);
  std::size_t returned = 0;
  while (cam->wait_frame(0)) ++returned;
  while (cam->take_back_buffer()) ++returned;
  EXPECT_EQ(returned, pool.slots());  // the buffers survived the lost stream
}

TEST(AravisCamera, WrongIdMissingFeatureAndOutOfRangeValueAreClearErrors) {
  GigeTestCell cell(100.0);
  cell.start_fakes();
  {
    auto config = cell.camera_config(0);
    config.id = "no-such-camera";
    const auto opened = AravisCamera::open(config);
    ASSERT_FALSE(opened.has_value());
    EXPECT_NE(opened.error().message.find("cam0"), std::string::npos) << opened.error().message;
    EXPECT_NE(opened.error().message.find("no-such-camera"), std::string::npos) << opened.error().message;
  }
  {
    auto config = cell.camera_config(0);
    config.exposure_us = 1e9;
    const auto opened = AravisCamera::open(config);
    ASSERT_FALSE(opened.has_value());
    EXPECT_NE(opened.error().message.find("ExposureTimeAbs"), std::string::npos) << opened.error().message;
    EXPECT_NE(opened.error().message.find("out of range"), std::string::npos) << opened.error().message;
  }
  {
    auto config = cell.camera_config(1);
    config.trigger_source = "Line1";  // the simulator has Line0 and Software
    const auto opened = AravisCamera::open(config);
    ASSERT_FALSE(opened.has_value());
    EXPECT_NE(opened.error().message.find("cam1"), std::string::npos) << opened.error().message;
    EXPECT_NE(opened.error().message.find("TriggerSource"), std::string::npos) << opened.error().message;
    EXPECT_NE(opened.error().message.find("Line1"), std::string::npos) << opened.error().message;
  }
  {
    // A camera whose GenICam description lacks TriggerSelector.
    std::string xml = aravis::FakeGigeCamera::builtin_genicam_xml();
    ASSERT_FALSE(xml.empty());
    for (std::size_t at = xml.find("TriggerSelector"); at != std::string::npos; at = xml.find("TriggerSelector", at)) {
      xml.replace(at, 15, "TriggerSelectoX");
    }
    const std::string file = ::testing::TempDir() + "/no-trigger-selector.xml";
    std::ofstream(file) << xml;
    cell.fakes[1]->stop();
    aravis::FakeGigeConfig f = cell.fakes[1]->config();
    f.genicam_xml = file;
    aravis::FakeGigeCamera odd(*cell.renderer, cell.throws, *cell.clock, cell.scene, f);
    ASSERT_TRUE(odd.start().has_value());
    const auto opened = AravisCamera::open(cell.camera_config(1));
    ASSERT_FALSE(opened.has_value());
    EXPECT_NE(opened.error().message.find("TriggerSelector"), std::string::npos) << opened.error().message;
    EXPECT_NE(opened.error().message.find("not available"), std::string::npos) << opened.error().message;
  }
}

const aravis::FeatureCheck* feature(const aravis::CameraSurvey& s, const std::string& name) {
  for (const auto& f : s.features) {
    if (f.feature == name) return &f;
  }
  return nullptr;
}

TEST(CameraSurvey, NamesModelSerialAddressAndTheFeaturesThePipelineNeeds) {
  GigeTestCell cell(100.0);
  cell.start_fakes();
  for (int c = 0; c < 2; ++c) {
    const std::string address = c == 0 ? "127.0.0.1" : "127.0.0.2";
    const auto found = aravis::survey_cameras(address);
    ASSERT_EQ(found.size(), 1u);
    const aravis::CameraSurvey& s = found[0];
    EXPECT_TRUE(s.opened) << s.open_error;
    EXPECT_EQ(s.serial, "DC" + std::to_string(c));
    EXPECT_EQ(s.model, "Fake");
    EXPECT_EQ(s.protocol, "GigEVision");
    EXPECT_EQ(s.address, address);
    EXPECT_TRUE(s.usable());
    const auto* source = feature(s, "TriggerSource");
    ASSERT_NE(source, nullptr);
    EXPECT_TRUE(source->present);
    EXPECT_NE(source->detail.find("Line0"), std::string::npos) << source->detail;
    const auto* exposure = feature(s, "ExposureTime|ExposureTimeAbs");
    ASSERT_NE(exposure, nullptr);
    EXPECT_EQ(exposure->detail, "ExposureTimeAbs");
  }
  // A camera without TriggerSelector: listed, the feature marked missing, not usable.
  std::string xml = aravis::FakeGigeCamera::builtin_genicam_xml();
  for (std::size_t at = xml.find("TriggerSelector"); at != std::string::npos; at = xml.find("TriggerSelector", at)) {
    xml.replace(at, 15, "TriggerSelectoX");
  }
  const std::string file = ::testing::TempDir() + "/survey-no-trigger-selector.xml";
  std::ofstream(file) << xml;
  cell.fakes[1]->stop();
  aravis::FakeGigeConfig f = cell.fakes[1]->config();
  f.genicam_xml = file;
  aravis::FakeGigeCamera odd(*cell.renderer, cell.throws, *cell.clock, cell.scene, f);
  ASSERT_TRUE(odd.start().has_value());
  const auto found = aravis::survey_cameras("127.0.0.2");
  ASSERT_EQ(found.size(), 1u);
  EXPECT_TRUE(found[0].opened);
  const auto* selector = feature(found[0], "TriggerSelector");
  ASSERT_NE(selector, nullptr);
  EXPECT_FALSE(selector->present);
  EXPECT_TRUE(selector->required);
  EXPECT_FALSE(found[0].usable());
  // A camera that is not there: not opened, the reason given.
  const auto none = aravis::survey_cameras("127.0.0.9");
  ASSERT_EQ(none.size(), 1u);
  EXPECT_FALSE(none[0].opened);
  EXPECT_NE(none[0].open_error.find("127.0.0.9"), std::string::npos) << none[0].open_error;
}

class Recorder final : public camera::FrameHandler {
 public:
  void on_frame(const camera::CapturedFrame& f) noexcept override {
    const auto n = count.load(std::memory_order_relaxed);
    if (n < frames.size()) frames[n] = f;
    on_caller_thread = on_caller_thread || std::this_thread::get_id() == caller;
    count.store(n + 1, std::memory_order_release);
  }
  std::thread::id caller = std::this_thread::get_id();
  std::array<camera::CapturedFrame, 4096> frames{};
  std::atomic<std::size_t> count{0};
  bool on_caller_thread = false;
};

TEST(AravisCamera, HandlerModeDeliversEveryFrameOnTheStreamThread) {
  GigeTestCell cell(100.0);
  cell.start_fakes();
  auto config = cell.camera_config(0);
  config.trigger_source = "Software";  // the driver's own trigger line
  auto cam = open_camera(config);
  ASSERT_TRUE(cam);
  TestPool pool(16, static_cast<std::size_t>(cell.scene.width) * cell.scene.height);
  auto recorder = std::make_unique<Recorder>();
  cam->set_frame_handler(recorder.get());
  give_all(*cam, pool);
  ASSERT_TRUE(cam->start().has_value());
  std::size_t seen = 0;
  int bit_exact = 0, complete = 0;
  RenderedLog log(*cell.fakes[0]);
  const std::int64_t end = mono_ns() + 20'000'000'000;
  while (complete < 200 && mono_ns() < end) {
    const std::size_t n = recorder->count.load(std::memory_order_acquire);
    for (; seen < n; ++seen) {
      const camera::CapturedFrame& f = recorder->frames[seen];
      if (f.status == camera::FrameStatus::complete) {
        ++complete;
        bit_exact += log.matches(f.trigger_sequence, f.window, aravis::pixel_hash(pool.slot(f.buffer_id), f.bytes));
      }
      EXPECT_TRUE(cam->queue_buffer(pool.buffer(f.buffer_id)));
    }
    EXPECT_FALSE(cam->wait_frame(10'000'000).has_value());  // handler mode: nothing queued for wait_frame
  }
  cam->stop();
  EXPECT_GE(complete, 200);
  EXPECT_EQ(bit_exact, complete);
  EXPECT_GE(cam->health().triggers_sent, 200u);
  EXPECT_FALSE(recorder->on_caller_thread);
}

}  // namespace
}  // namespace dartcatch::test
