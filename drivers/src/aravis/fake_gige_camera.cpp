#include "dartcatch/drivers/aravis/fake_gige_camera.hpp"

#include <arv.h>

#include <atomic>
#include <ctime>
#include <mutex>

#include "dartcatch/drivers/sim/cell.hpp"
#include "dartcatch/drivers/sim/clock_timeline.hpp"

namespace dartcatch::aravis {

namespace {

std::int64_t clock_ns(clockid_t id) {
  timespec ts{};
  clock_gettime(id, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

}  // namespace

std::uint64_t pixel_hash(const std::uint8_t* data, std::size_t bytes) {
  std::uint64_t h = 1469598103934665603ULL;
  for (std::size_t i = 0; i < bytes; ++i) h = (h ^ data[i]) * 1099511628211ULL;
  return h;
}

struct FakeGigeCamera::Impl {
  Impl(const sim::Renderer& r, const std::vector<sim::Throw>& t, const sim::TriggerClock& c, const sim::SceneConfig& s,
       const FakeGigeConfig& cfg)
      : renderer(r), throws(t), clock(c), timeline(c), scene(s), config(cfg) {}

  const sim::Renderer& renderer;
  const std::vector<sim::Throw>& throws;
  const sim::TriggerClock& clock;
  sim::ClockTimeline timeline;
  sim::SceneConfig scene;
  FakeGigeConfig config;
  ArvGvFakeCamera* gv = nullptr;
  std::atomic<std::uint64_t> frames{0};
  mutable std::mutex log_mutex;
  std::vector<RenderedFrame> log = std::vector<RenderedFrame>(4096);
  std::size_t log_next = 0;

  static void fill(ArvBuffer* buffer, void* data, guint32, guint32, ArvPixelFormat) {
    static_cast<Impl*>(data)->render(buffer);
  }

  // Runs on the simulator's thread after it accepted a trigger: the exposure of the last
  // trigger, as the simulated camera renders it.
  void render(ArvBuffer* buffer) {
    ArvFakeCamera* fake = arv_gv_fake_camera_get_fake_camera(gv);
    guint32 x = 0, y = 0, w = 0, h = 0;
    arv_fake_camera_read_register(fake, ARV_FAKE_CAMERA_REGISTER_X_OFFSET, &x);
    arv_fake_camera_read_register(fake, ARV_FAKE_CAMERA_REGISTER_Y_OFFSET, &y);
    arv_fake_camera_read_register(fake, ARV_FAKE_CAMERA_REGISTER_WIDTH, &w);
    arv_fake_camera_read_register(fake, ARV_FAKE_CAMERA_REGISTER_HEIGHT, &h);
    auto* out = static_cast<std::uint8_t*>(const_cast<void*>(arv_buffer_get_data(buffer, nullptr)));
    if (out == nullptr) return;
    const std::int64_t mono = clock_ns(CLOCK_MONOTONIC);
    const std::int64_t wall_minus_mono = clock_ns(CLOCK_REALTIME) - mono;
    // The last trigger: the simulator answers a trigger within its poll period (1 ms), far
    // inside a frame period. A thread delayed past the next trigger renders that one (the
    // frame then repeats a sequence: the driver reports it as the camera stamped it).
    const std::int64_t seq = std::max<std::int64_t>(timeline.sequence_at_or_before(mono), 0);
    const std::int64_t exposure_start =
        sim::exposure_start_ns(scene, config.camera, sim::TriggerEvent{seq, clock.trigger_ns(seq)});
    const sim::Window window{static_cast<int>(x), static_cast<int>(y), static_cast<int>(w), static_cast<int>(h)};
    renderer.render_into(out, static_cast<std::ptrdiff_t>(w), config.camera, seq, clock.scene_ns(exposure_start),
                         scene.exposure_ns, window, throws);
    arv_buffer_set_timestamp(buffer, static_cast<guint64>(exposure_start + wall_minus_mono));
    RenderedFrame r{seq, window.x, window.y, window.width, window.height,
                    pixel_hash(out, static_cast<std::size_t>(w) * static_cast<std::size_t>(h))};
    {
      const std::lock_guard lock(log_mutex);  // the simulator's thread and tests, not a hot path
      log[log_next++ % log.size()] = r;
    }
    frames.fetch_add(1, std::memory_order_relaxed);
  }
};

FakeGigeCamera::FakeGigeCamera(const sim::Renderer& renderer, const std::vector<sim::Throw>& throws,
                               const sim::TriggerClock& clock, const sim::SceneConfig& scene,
                               const FakeGigeConfig& config)
    : config_(config), impl_(std::make_unique<Impl>(renderer, throws, clock, scene, config)) {}

FakeGigeCamera::~FakeGigeCamera() { stop(); }

Result<void> FakeGigeCamera::start() {
  const std::string who = "simulated GigE camera " + device_id() + " on " + config_.address;
  if (impl_->gv != nullptr) return {};
  if (config_.camera < 0 || config_.camera >= impl_->renderer.camera_count()) {
    return fail(who + ": camera index " + std::to_string(config_.camera) + " not in the rig");
  }
  ArvGvFakeCamera* gv =
      config_.genicam_xml.empty()
          ? arv_gv_fake_camera_new(config_.address.c_str(), config_.serial.c_str())
          : arv_gv_fake_camera_new_full(config_.address.c_str(), config_.serial.c_str(), config_.genicam_xml.c_str());
  if (gv == nullptr || arv_gv_fake_camera_is_running(gv) == FALSE) {
    if (gv != nullptr) g_object_unref(gv);
    return fail(who + ": cannot serve (is " + config_.address +
                " an address of a local interface, and UDP port 3956 on it free? 127.0.0.2 needs a private network "
                "namespace: docs/cameras.md)");
  }
  impl_->gv = gv;
  ArvFakeCamera* fake = arv_gv_fake_camera_get_fake_camera(gv);
  arv_fake_camera_set_fill_pattern(fake, &Impl::fill, impl_.get());
  arv_fake_camera_set_trigger_frequency(fake, config_.trigger_poll_hz);
  set_lost_packet_ratio(config_.lost_packet_ratio);
  return {};
}

void FakeGigeCamera::stop() {
  if (impl_->gv == nullptr) return;
  g_object_unref(impl_->gv);  // joins the simulator's thread and closes its sockets
  impl_->gv = nullptr;
}

bool FakeGigeCamera::running() const { return impl_->gv != nullptr; }

void FakeGigeCamera::set_lost_packet_ratio(double ratio) {
  config_.lost_packet_ratio = ratio;
  if (impl_->gv != nullptr) g_object_set(impl_->gv, "gvsp-lost-ratio", ratio, nullptr);
}

std::uint64_t FakeGigeCamera::frames_rendered() const { return impl_->frames.load(); }

std::vector<RenderedFrame> FakeGigeCamera::rendered_log() const {
  const std::lock_guard lock(impl_->log_mutex);
  std::vector<RenderedFrame> out;
  const std::size_t n = std::min(impl_->log_next, impl_->log.size());
  for (std::size_t i = impl_->log_next - n; i < impl_->log_next; ++i) out.push_back(impl_->log[i % impl_->log.size()]);
  return out;
}

std::string FakeGigeCamera::builtin_genicam_xml() {
  ArvFakeCamera* fake = arv_fake_camera_new("XML");
  std::size_t size = 0;
  const char* xml = fake != nullptr ? arv_fake_camera_get_genicam_xml(fake, &size) : nullptr;
  std::string out = xml != nullptr ? std::string(xml, size) : std::string();
  if (fake != nullptr) g_object_unref(fake);
  return out;
}

}  // namespace dartcatch::aravis
