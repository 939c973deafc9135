#include "dartcatch/drivers/aravis/fake_gige_camera.hpp"

#include <arv.h>

#include <pthread.h>
#include <sched.h>

#include <atomic>
#include <ctime>
#include <mutex>
#include <thread>

#include "dartcatch/drivers/sim/cell.hpp"
#include "dartcatch/drivers/sim/clock_timeline.hpp"
#include "dartcatch/drivers/spsc_queue.hpp"

namespace dartcatch::aravis {

namespace {

std::int64_t clock_ns(clockid_t id) {
  timespec ts{};
  clock_gettime(id, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

void make_realtime(int priority) {
  if (priority <= 0) return;
  sched_param param{};
  param.sched_priority = priority;
  pthread_setschedparam(pthread_self(), SCHED_FIFO, &param);  // refused: normal priority, still correct
}

// Registers of Aravis's simulator (arvfakecamera.h) for the FrameStart trigger.
constexpr guint32 kTriggerSourceLine0 = 0;
constexpr guint32 kTriggerSourceSoftware = 1;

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
  bool simulator_thread_tuned = false;  // the simulator's thread only

  // The Line0 input. Aravis's simulator only exposes on its software-trigger register while
  // TriggerSource reads Software, so a pulse sets both, and the render that answers the last
  // pending pulse puts Line0 back: TriggerSource reads Software for the moment between
  // (~1 ms). Pulses wait in a queue, as in a camera's frame memory: a moment the simulator's
  // thread is kept off the CPU delays frames, it loses none (unless 16 are waiting).
  std::thread line;
  std::atomic<bool> line_stop{false};
  dartcatch::detail::SpscQueue<std::int64_t> line_pending{16};  // pulses not yet exposed, oldest first
  std::atomic<bool> line_pressed{false};                   // TriggerSource is Software because of pulses
  std::atomic<bool> line_press_out{false};                 // the software-trigger register is set, not yet taken
  // Pulses before this sequence were made stale by an acquisition stop. Only the render pops
  // the queue (one consumer), so the line thread marks them instead of draining.
  std::atomic<std::int64_t> line_stale_before{0};
  std::atomic<std::uint64_t> line_pulses{0}, line_overlaps{0};
  mutable std::mutex log_mutex;
  std::vector<RenderedFrame> log = std::vector<RenderedFrame>(4096);
  std::size_t log_next = 0;

  static void fill(ArvBuffer* buffer, void* data, guint32, guint32, ArvPixelFormat) {
    static_cast<Impl*>(data)->render(buffer);
  }

  // Runs on the simulator's thread after it accepted a trigger: the exposure of the last
  // trigger, as the simulated camera renders it.
  void render(ArvBuffer* buffer) {
    if (!simulator_thread_tuned) {
      simulator_thread_tuned = true;
      make_realtime(config.thread_priority);
    }
    ArvFakeCamera* fake = arv_gv_fake_camera_get_fake_camera(gv);
    // Line0: this frame took the outstanding press; the press for the next waiting pulse is
    // made exactly once, here or by the line thread, whichever comes second (press_out).
    if (line_pressed.load()) line_press_out.store(false);
    std::int64_t pulsed = line_pending.pop().value_or(-1);
    while (pulsed >= 0 && pulsed < line_stale_before.load()) pulsed = line_pending.pop().value_or(-1);
    if (line_pressed.load()) {
      if (line_pending.free_slots() == line_pending.capacity()) {
        line_pressed.store(false);
        arv_fake_camera_write_register(fake, ARV_FAKE_CAMERA_REGISTER_TRIGGER_SOURCE, kTriggerSourceLine0);
      }
      // A pulse waiting (or one that came in between) must not wait for the one after it.
      if (line_pending.free_slots() < line_pending.capacity()) press(fake);
    }
    guint32 x = 0, y = 0, w = 0, h = 0;
    arv_fake_camera_read_register(fake, ARV_FAKE_CAMERA_REGISTER_X_OFFSET, &x);
    arv_fake_camera_read_register(fake, ARV_FAKE_CAMERA_REGISTER_Y_OFFSET, &y);
    arv_fake_camera_read_register(fake, ARV_FAKE_CAMERA_REGISTER_WIDTH, &w);
    arv_fake_camera_read_register(fake, ARV_FAKE_CAMERA_REGISTER_HEIGHT, &h);
    auto* out = static_cast<std::uint8_t*>(const_cast<void*>(arv_buffer_get_data(buffer, nullptr)));
    if (out == nullptr) return;
    const std::int64_t mono = clock_ns(CLOCK_MONOTONIC);
    const std::int64_t wall_minus_mono = clock_ns(CLOCK_REALTIME) - mono;
    // Line0: the trigger that pulsed, however late the simulator's thread got to it. Software:
    // the last trigger before now (the simulator answers within its 1 ms poll; a command that
    // reaches it after the next trigger time is taken for that trigger, as a camera exposing
    // when the command arrives would).
    const std::int64_t seq =
        pulsed >= 0 ? pulsed : std::max<std::int64_t>(timeline.sequence_at_or_before(mono), 0);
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

  // TriggerSource reads Software while pulses wait, and the software-trigger register is set
  // once per exposure: a second press for the same pulse would give a frame with no pulse.
  void press(ArvFakeCamera* fake) {
    line_pressed.store(true);
    arv_fake_camera_write_register(fake, ARV_FAKE_CAMERA_REGISTER_TRIGGER_SOURCE, kTriggerSourceSoftware);
    if (!line_press_out.exchange(true)) arv_fake_camera_write_register(fake, ARV_FAKE_CAMERA_REGISTER_TRIGGER_SOFTWARE, 1);
  }

  // The cell's trigger line into Line0: a pulse at each trigger time while the camera is
  // acquiring with TriggerMode On on Line0.
  void line_loop() {
    pthread_setname_np(pthread_self(), "fake-gige-line");
    make_realtime(config.thread_priority);
    std::int64_t seq = timeline.sequence_at_or_before(clock_ns(CLOCK_MONOTONIC)) + 1;
    while (!line_stop.load()) {
      const std::int64_t due = clock.trigger_ns(seq);
      const std::int64_t now = clock_ns(CLOCK_MONOTONIC);
      if (now < due) {
        // Short slices so stop() is noticed.
        const std::int64_t until = std::min(due, now + 20'000'000);
        timespec ts{static_cast<time_t>(until / 1'000'000'000), static_cast<long>(until % 1'000'000'000)};
        clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
        continue;
      }
      ArvFakeCamera* fake = arv_gv_fake_camera_get_fake_camera(gv);
      guint32 mode = 0, source = 0, acquiring = 0;
      arv_fake_camera_read_register(fake, ARV_FAKE_CAMERA_REGISTER_TRIGGER_MODE, &mode);
      arv_fake_camera_read_register(fake, ARV_FAKE_CAMERA_REGISTER_TRIGGER_SOURCE, &source);
      arv_fake_camera_read_register(fake, ARV_FAKE_CAMERA_REGISTER_ACQUISITION, &acquiring);
      const bool on_line0 = source == kTriggerSourceLine0 || (source == kTriggerSourceSoftware && line_pressed.load());
      if (mode == 1 && on_line0 && acquiring != 0) {
        line_pulses.fetch_add(1, std::memory_order_relaxed);
        if (!line_pending.push(seq)) line_overlaps.fetch_add(1, std::memory_order_relaxed);
        press(fake);
      } else if (acquiring == 0 && line_pending.free_slots() < line_pending.capacity()) {
        // Acquisition stopped before these pulses were exposed: no frames for them, after a
        // restart either.
        line_stale_before.store(seq);
        arv_fake_camera_write_register(fake, ARV_FAKE_CAMERA_REGISTER_TRIGGER_SOFTWARE, 0);
        line_press_out.store(false);
      }
      ++seq;
    }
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
  impl_->simulator_thread_tuned = false;  // a new simulator thread
  // No consumer yet: a new simulator takes no trigger before acquisition starts.
  while (impl_->line_pending.pop()) {
  }
  impl_->line_stale_before.store(0);
  impl_->line_pressed.store(false);
  impl_->line_press_out.store(false);
  impl_->line_stop.store(false);
  impl_->line = std::thread([impl = impl_.get()] { impl->line_loop(); });
  return {};
}

void FakeGigeCamera::stop() {
  if (impl_->gv == nullptr) return;
  impl_->line_stop.store(true);
  if (impl_->line.joinable()) impl_->line.join();
  g_object_unref(impl_->gv);  // joins the simulator's thread and closes its sockets
  impl_->gv = nullptr;
}

bool FakeGigeCamera::running() const { return impl_->gv != nullptr; }

void FakeGigeCamera::set_lost_packet_ratio(double ratio) {
  config_.lost_packet_ratio = ratio;
  if (impl_->gv != nullptr) g_object_set(impl_->gv, "gvsp-lost-ratio", ratio, nullptr);
}

std::uint64_t FakeGigeCamera::frames_rendered() const { return impl_->frames.load(); }

FakeLineCounters FakeGigeCamera::line_counters() const {
  return FakeLineCounters{impl_->line_pulses.load(), impl_->line_overlaps.load()};
}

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
