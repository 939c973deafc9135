// dartcatch record: the configured cameras (sim, aravis, aravis-fake) -> a recording in the
// documented format (docs/recording-format.md) with the triggers, so real sessions can be
// replayed (`dartcatch replay`). With a simulated scene (sim, aravis-fake) the truth and the
// impacts are written too, so `dartcatch eval` can score a replay of what crossed the network.
// Times are written relative to the cell's first trigger (scene time), as `dartcatch sim` does.
#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <thread>
#include <vector>

#include "cli_args.hpp"
#include "dartcatch/drivers/recording.hpp"
#include "dartcatch/rt/runtime/clock.hpp"
#include "dartcatch/tools/commands.hpp"
#include "dartcatch/tools/run_config.hpp"
#include "live_cell.hpp"

namespace dartcatch::tools {

namespace {

std::atomic<bool> g_record_stop{false};
void on_signal(int) { g_record_stop.store(true); }

// One camera's buffers: the camera writes into them, the recorder writes them out and gives
// them back (the camera never waits for the disk longer than its buffers last).
struct CameraBuffers {
  std::size_t bytes = 0;
  std::vector<std::uint8_t> memory;
  BayerImage image;  // reused: one frame's copy for the writer
  std::int64_t last_seq = -1;
  std::uint64_t written = 0, incomplete = 0, missing = 0, out_of_order = 0;
};

}  // namespace

int run_record(Args args) {
  std::string config_file, out;
  double duration = 10.0;
  int buffers = 32;
  ArgParser parser("dartcatch record",
                   "Records the configured cameras (cameras: sim, aravis or aravis-fake) with their triggers into a\n"
                   "recording (docs/recording-format.md) for `dartcatch replay`.");
  parser.option("config", &config_file, "configuration file (the cameras and sim keys are used; docs/configuration.md)");
  parser.option("out", &out, "recording directory to create (must not exist)");
  parser.option("duration", &duration, "seconds to record (default 10)");
  parser.option("buffers", &buffers, "frame buffers per camera (default 32)");
  if (const int code = parse_or_exit_code(parser, args); code >= 0) return code;
  if (out.empty()) {
    std::fprintf(stderr, "dartcatch record: --out DIR is required\n");
    return 2;
  }
  if (duration <= 0.0 || buffers < 2 || buffers > 1024) {
    std::fprintf(stderr, "dartcatch record: --duration must be > 0 and --buffers 2..1024\n");
    return 2;
  }
  RunConfig config;
  if (!config_file.empty()) {
    auto loaded = load_run_config(config_file);
    if (!loaded) {
      std::fprintf(stderr, "dartcatch record: %s\n", loaded.error().message.c_str());
      return 2;
    }
    config = std::move(*loaded);
  }
  config.duration_s = duration;
  config.pipeline.pool_slots = static_cast<std::uint32_t>(buffers);
  if (auto valid = validate_run_config(config); !valid) {
    std::fprintf(stderr, "dartcatch record: %s\n", valid.error().message.c_str());
    return 2;
  }

  auto made = make_live_cell(config, 1'000'000'000);
  if (!made) {
    std::fprintf(stderr, "dartcatch record: %s\n", made.error().message.c_str());
    return 1;
  }
  LiveCell& cell = **made;
  const std::vector<camera::Camera*> cameras = cell.cameras();
  std::vector<std::string> names;
  for (std::size_t i = 0; i < cameras.size(); ++i) names.push_back("cam" + std::to_string(i));
  auto writer = RecordingWriter::create(out, names, cell.calibrations(), cell.exposure_ns());
  if (!writer) {
    std::fprintf(stderr, "dartcatch record: %s\n", writer.error().message.c_str());
    return 1;
  }
  const std::int64_t epoch = cell.epoch_ns();
  std::vector<CameraBuffers> bufs(cameras.size());
  for (std::size_t c = 0; c < cameras.size(); ++c) {
    const camera::CameraInfo& info = cameras[c]->info();
    bufs[c].bytes = static_cast<std::size_t>(info.sensor_width) * static_cast<std::size_t>(info.sensor_height);
    bufs[c].memory.resize(bufs[c].bytes * static_cast<std::size_t>(buffers));
    bufs[c].image = BayerImage(info.sensor_width, info.sensor_height);
    for (int id = 0; id < buffers; ++id) {
      cameras[c]->queue_buffer(camera::FrameBuffer{bufs[c].memory.data() + bufs[c].bytes * static_cast<std::size_t>(id),
                                                   bufs[c].bytes, static_cast<std::uint32_t>(id)});
    }
  }
  for (camera::Camera* cam : cameras) {
    if (auto started = cam->start(); !started) {
      std::fprintf(stderr, "dartcatch record: %s\n", started.error().message.c_str());
      return 1;
    }
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  std::printf("dartcatch record: %s -> %s, %.1f s\n", cell.description().c_str(), out.c_str(), duration);
  std::fflush(stdout);

  // Frames until the last trigger of the duration has had time to arrive.
  const std::int64_t last_seq = static_cast<std::int64_t>(duration * config.sim.scene.fps) - 1;
  const std::int64_t end_ns = epoch + static_cast<std::int64_t>(duration * 1e9) + 200'000'000;
  std::string error;
  auto write_frame = [&](std::size_t c, const camera::CapturedFrame& f) {
    CameraBuffers& b = bufs[c];
    if (f.trigger_sequence <= b.last_seq || f.trigger_sequence > last_seq || f.window.empty() ||
        static_cast<std::size_t>(f.window.width) * static_cast<std::size_t>(f.window.height) > b.bytes) {
      ++b.out_of_order;  // repeats, or after the recorded duration: the format wants seq increasing
      return;
    }
    for (std::int64_t s = b.last_seq + 1; s < f.trigger_sequence && error.empty(); ++s) {
      FrameRow gap;
      gap.seq = s;
      gap.status = FrameStatus::missing;
      gap.t_ns = cell.trigger_ns(s) >= 0 ? cell.trigger_ns(s) - epoch : 0;
      if (auto r = writer->add_frame(c, gap, nullptr); !r) error = r.error().message;
      ++b.missing;
    }
    FrameRow row;
    row.seq = f.trigger_sequence;
    row.t_ns = f.exposure_start_ns - epoch;
    row.roi_x = f.window.x;
    row.roi_y = f.window.y;
    row.width = f.window.width;
    row.height = f.window.height;
    row.status = f.status == camera::FrameStatus::complete ? FrameStatus::ok : FrameStatus::incomplete;
    b.image.width = f.window.width;
    b.image.height = f.window.height;
    b.image.offset_x = f.window.x;
    b.image.offset_y = f.window.y;
    b.image.pixels.resize(static_cast<std::size_t>(f.window.width) * static_cast<std::size_t>(f.window.height));
    std::memcpy(b.image.pixels.data(), b.memory.data() + b.bytes * f.buffer_id, std::min<std::size_t>(b.image.pixels.size(), b.bytes));
    if (auto r = writer->add_frame(c, row, &b.image); !r) error = r.error().message;
    b.last_seq = f.trigger_sequence;
    ++(row.status == FrameStatus::ok ? b.written : b.incomplete);
  };
  while (!g_record_stop.load() && error.empty() && rt::monotonic_ns() < end_ns) {
    bool any = false;
    for (std::size_t c = 0; c < cameras.size(); ++c) {
      if (auto f = cameras[c]->wait_frame(any ? 0 : 2'000'000)) {
        any = true;
        write_frame(c, *f);
        cameras[c]->queue_buffer(camera::FrameBuffer{bufs[c].memory.data() + bufs[c].bytes * f->buffer_id, bufs[c].bytes,
                                                     f->buffer_id});
      }
    }
    for (const std::string& w : cell.take_warnings()) std::fprintf(stderr, "dartcatch record: warning: %s\n", w.c_str());
  }
  for (camera::Camera* cam : cameras) cam->stop();
  for (std::size_t c = 0; c < cameras.size(); ++c) {
    while (auto f = cameras[c]->wait_frame(0)) {
      if (error.empty()) write_frame(c, *f);
    }
  }
  const std::int64_t recorded_last = std::max_element(bufs.begin(), bufs.end(), [](const auto& a, const auto& b) {
                                       return a.last_seq < b.last_seq;
                                     })->last_seq;
  // The trigger line (when the host knows its times), and what the scene held.
  for (std::int64_t s = 0; s <= recorded_last && error.empty(); ++s) {
    if (cell.trigger_ns(s) < 0) break;
    if (auto r = writer->add_trigger({s, cell.trigger_ns(s) - epoch}); !r) error = r.error().message;
  }
  const sim::DartGeometry geometry;
  for (const sim::Throw& t : cell.throws()) {
    if (!error.empty() || cell.trigger_ns(0) < 0) break;
    if (t.impact_ns > cell.trigger_ns(recorded_last) - epoch) continue;  // beyond what was recorded
    for (std::int64_t s = 0; s <= recorded_last && error.empty(); ++s) {
      const std::int64_t tn = cell.trigger_ns(s) - epoch;
      if (tn < t.release_ns || tn > t.impact_ns) continue;
      const sim::DartPose pose = sim::dart_pose(t, tn);
      TruthRow truth{t.id, s, tn, pose.com, pose.tip(geometry), pose.tail(geometry)};
      if (auto r = writer->add_truth(truth); !r) error = r.error().message;
    }
    if (error.empty()) {
      if (auto r = writer->add_impact({t.id, t.impact_ns, t.impact_xy.x(), t.impact_xy.y()}); !r) error = r.error().message;
    }
  }
  if (error.empty()) {
    if (auto r = writer->finish(); !r) error = r.error().message;
  }
  if (!error.empty()) {
    std::fprintf(stderr, "dartcatch record: %s\n", error.c_str());
    return 1;
  }
  for (std::size_t c = 0; c < cameras.size(); ++c) {
    const CameraBuffers& b = bufs[c];
    std::printf("%s: %llu frames ok, %llu incomplete, %llu missing (no frame for the trigger), %llu not written (repeat, no window, or "
                "after the duration)\n",
                names[c].c_str(), static_cast<unsigned long long>(b.written), static_cast<unsigned long long>(b.incomplete),
                static_cast<unsigned long long>(b.missing), static_cast<unsigned long long>(b.out_of_order));
  }
  for (const std::string& line : cell.camera_report()) std::printf("camera %s\n", line.c_str());
  std::printf("recorded triggers 0..%lld into %s\n", static_cast<long long>(recorded_last), out.c_str());
  return 0;
}

}  // namespace dartcatch::tools
