#include "dartcatch/drivers/sim/cell.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "dartcatch/drivers/recording.hpp"
#include "dartcatch/drivers/sim/renderer.hpp"
#include "sim/random.hpp"

namespace dartcatch::sim {

namespace {
constexpr std::int64_t kMarginNs = 100'000'000;  // triggers before the first release / after the last impact
constexpr double kExposureJitterNs = 2'000.0;    // camera's own trigger-to-exposure jitter, ±
}  // namespace

std::vector<TriggerEvent> trigger_schedule(const SceneConfig& config, const std::vector<Throw>& throws) {
  std::vector<TriggerEvent> triggers;
  if (throws.empty() || config.fps <= 0.0) return triggers;
  const double period_ns = 1e9 / config.fps;
  const std::int64_t start = throws.front().release_ns - kMarginNs;
  std::int64_t end = 0;
  for (const Throw& t : throws) end = std::max(end, t.impact_ns);
  end += kMarginNs;
  // One free-running trigger stream: nominal times on a fixed grid, each with its own jitter.
  const auto count = static_cast<std::int64_t>(std::floor(static_cast<double>(end - start) / period_ns)) + 1;
  triggers.reserve(static_cast<std::size_t>(count));
  for (std::int64_t k = 0; k < count; ++k) {
    const double jitter = config.trigger_jitter_ns *
                          detail::normal_from_key(detail::hash_key(
                              {config.seed, detail::tag(detail::Stream::triggers), static_cast<std::uint64_t>(k)}));
    const double t = static_cast<double>(start) + static_cast<double>(k) * period_ns + jitter;
    triggers.push_back({k, static_cast<std::int64_t>(std::llround(t))});
  }
  return triggers;
}

std::int64_t exposure_start_ns(const SceneConfig& config, int camera, const TriggerEvent& trigger) {
  double delay = 0.0;
  if (!config.exposure_delay_ns.empty()) {
    const auto i = std::min(static_cast<std::size_t>(std::max(camera, 0)), config.exposure_delay_ns.size() - 1);
    delay = config.exposure_delay_ns[i];
  }
  const double u = detail::unit_from_key(detail::hash_key({config.seed, detail::tag(detail::Stream::exposure),
                                                           static_cast<std::uint64_t>(camera),
                                                           static_cast<std::uint64_t>(trigger.seq)}));
  return trigger.t_ns + static_cast<std::int64_t>(std::llround(delay + (2.0 * u - 1.0) * kExposureJitterNs));
}

namespace {

struct FrameFate {
  FrameStatus status = FrameStatus::ok;
  int lost_from_row = 0;  // incomplete frames: rows from here on are 0
};

FrameFate frame_fate(const SceneConfig& config, int camera, std::int64_t seq) {
  auto draw = [&](detail::Stream s) {
    return detail::unit_from_key(detail::hash_key(
        {config.seed, detail::tag(s), static_cast<std::uint64_t>(camera), static_cast<std::uint64_t>(seq)}));
  };
  FrameFate fate;
  const bool may_drop = config.drop_camera < 0 || config.drop_camera == camera;
  if (may_drop && draw(detail::Stream::drops) < config.drop_probability) {
    fate.status = FrameStatus::missing;
  } else {
    const double u = draw(detail::Stream::incomplete);
    if (u < config.incomplete_probability) {
      fate.status = FrameStatus::incomplete;
      // The same draw, rescaled, picks the row where packets stopped arriving.
      const double where = config.incomplete_probability > 0.0 ? u / config.incomplete_probability : 0.0;
      fate.lost_from_row = static_cast<int>(where * config.height);
    }
  }
  return fate;
}

}  // namespace

Result<void> write_scene_recording(const std::filesystem::path& dir, const SceneConfig& config,
                                   const Progress& progress) {
  if (config.cameras < 1) return fail("scene: need at least one camera, got " + std::to_string(config.cameras));
  if (config.fps <= 0.0) return fail("scene: fps must be positive");
  const DartGeometry geometry;
  const std::vector<Throw> throws = generate_throws(config, geometry);
  const std::vector<CameraCalibration> rig = default_rig(config);
  const std::vector<TriggerEvent> triggers = trigger_schedule(config, throws);
  const Renderer renderer(config, geometry, rig, throws);

  std::vector<std::string> names;
  for (int i = 0; i < config.cameras; ++i) names.push_back("cam" + std::to_string(i));
  auto writer = RecordingWriter::create(dir, names, rig, config.exposure_ns);
  if (!writer) return std::unexpected(writer.error());

  const std::size_t total = triggers.size() * static_cast<std::size_t>(config.cameras);
  std::size_t done = 0;
  for (const TriggerEvent& trigger : triggers) {
    if (auto r = writer->add_trigger({trigger.seq, trigger.t_ns}); !r) return r;
    for (int cam = 0; cam < config.cameras; ++cam) {
      FrameRow row;
      row.seq = trigger.seq;
      row.t_ns = exposure_start_ns(config, cam, trigger);
      row.width = config.width;
      row.height = config.height;
      const FrameFate fate = frame_fate(config, cam, trigger.seq);
      row.status = fate.status;
      Result<void> added;
      if (fate.status == FrameStatus::missing) {
        added = writer->add_frame(static_cast<std::size_t>(cam), row, nullptr);
      } else {
        BayerImage image = renderer.render_full(cam, trigger.seq, row.t_ns, config.exposure_ns, throws);
        if (fate.status == FrameStatus::incomplete) {
          std::fill(image.pixels.begin() + static_cast<std::ptrdiff_t>(fate.lost_from_row) * image.width,
                    image.pixels.end(), std::uint8_t{0});
        }
        added = writer->add_frame(static_cast<std::size_t>(cam), row, &image);
      }
      if (!added) return added;
      ++done;
      if (progress) progress(done, total);
    }
  }

  for (const Throw& t : throws) {
    for (const TriggerEvent& trigger : triggers) {
      if (trigger.t_ns < t.release_ns || trigger.t_ns > t.impact_ns) continue;
      const DartPose pose = dart_pose(t, trigger.t_ns);
      TruthRow truth;
      truth.throw_id = t.id;
      truth.seq = trigger.seq;
      truth.t_ns = trigger.t_ns;
      truth.com = pose.com;
      truth.tip = pose.tip(geometry);
      truth.tail = pose.tail(geometry);
      if (auto r = writer->add_truth(truth); !r) return r;
    }
    if (auto r = writer->add_impact({t.id, t.impact_ns, t.impact_xy.x(), t.impact_xy.y()}); !r) return r;
  }
  return writer->finish();
}

}  // namespace dartcatch::sim
