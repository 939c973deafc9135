#include "dartcatch/drivers/sim/sim_camera.hpp"

#include <linux/futex.h>
#include <pthread.h>
#include <sys/prctl.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <climits>
#include <cmath>
#include <ctime>
#include <string>
#include <system_error>
#include <thread>

#include "dartcatch/drivers/sim/cell.hpp"
#include "sim/random.hpp"
#include "dartcatch/drivers/spsc_queue.hpp"
#include "dartcatch/drivers/monotonic_time.hpp"

namespace dartcatch::sim {

namespace {

using camera::CapturedFrame;
using camera::FrameBuffer;
using camera::FrameStatus;

// The longest the sensor sleeps in one go: how soon it notices stop().
constexpr std::int64_t kSleepSliceNs = 2'000'000;
// random.hpp's Stream enum has no entry for late delivery (recordings have no such fault); a
// tag of our own, far from the enum's small values, keeps this stream apart from theirs.
constexpr std::uint64_t kLateStreamTag = 0x4C415445'00000001ULL;

std::int64_t now_ns() noexcept { return dartcatch::detail::monotonic_now_ns(); }

// The delivery word is a plain 32-bit futex; std::atomic<uint32_t> has the same layout.
static_assert(sizeof(std::atomic<std::uint32_t>) == sizeof(std::uint32_t));
static_assert(std::atomic<std::uint32_t>::is_always_lock_free);

void futex_wait(std::atomic<std::uint32_t>& word, std::uint32_t expected, std::int64_t timeout_ns) {
  const timespec rel = dartcatch::detail::to_timespec(timeout_ns);
  syscall(SYS_futex, reinterpret_cast<std::uint32_t*>(&word), FUTEX_WAIT_PRIVATE, expected, &rel, nullptr, 0);
}

void futex_wake_all(std::atomic<std::uint32_t>& word) {
  syscall(SYS_futex, reinterpret_cast<std::uint32_t*>(&word), FUTEX_WAKE_PRIVATE, INT_MAX, nullptr, nullptr, 0);
}

// Windows travel between threads as one 64-bit word: x, y, width, height, 16 bits each.
std::uint64_t pack(const SensorWindow& w) {
  auto field = [](int v) { return static_cast<std::uint64_t>(static_cast<std::uint16_t>(v)); };
  return field(w.x) | (field(w.y) << 16) | (field(w.width) << 32) | (field(w.height) << 48);
}

SensorWindow unpack(std::uint64_t bits) {
  auto field = [&](int shift) { return static_cast<int>((bits >> shift) & 0xFFFF); };
  return SensorWindow{field(0), field(16), field(32), field(48)};
}

// What the sensor reads for a request: clipped to the sensor, offsets rounded down to even (the
// window grows by that column/row so it still covers what was asked); empty or wholly off the
// sensor means the full frame.
SensorWindow readout_window(const SensorWindow& request, int sensor_w, int sensor_h) {
  const SensorWindow full{0, 0, sensor_w, sensor_h};
  if (request.empty()) return full;
  const std::int64_t x0 = std::max(request.x, 0) & ~1, y0 = std::max(request.y, 0) & ~1;
  const std::int64_t x1 = std::min<std::int64_t>(std::int64_t{request.x} + request.width, sensor_w);
  const std::int64_t y1 = std::min<std::int64_t>(std::int64_t{request.y} + request.height, sensor_h);
  if (x1 <= x0 || y1 <= y0) return full;
  return SensorWindow{static_cast<int>(x0), static_cast<int>(y0), static_cast<int>(x1 - x0),
                      static_cast<int>(y1 - y0)};
}

struct FrameFate {
  bool dropped = false;
  bool incomplete = false;
  double lost_from = 0.0;  // incomplete: fraction of the rows that did arrive
  bool late = false;
};

// Same keys as the recording's drops and incomplete frames (cell.cpp), with this camera's
// probabilities.
FrameFate frame_fate(const SceneConfig& scene, const SimCameraConfig& config, std::int64_t seq) {
  auto draw = [&](std::uint64_t stream) {
    return detail::unit_from_key(detail::hash_key(
        {scene.seed, stream, static_cast<std::uint64_t>(config.camera), static_cast<std::uint64_t>(seq)}));
  };
  FrameFate fate;
  if (draw(detail::tag(detail::Stream::drops)) < config.drop_probability) {
    fate.dropped = true;
    return fate;
  }
  const double u = draw(detail::tag(detail::Stream::incomplete));
  if (u < config.incomplete_probability) {
    fate.incomplete = true;
    fate.lost_from = u / config.incomplete_probability;  // the same draw, rescaled, as in cell.cpp
  }
  fate.late = draw(kLateStreamTag) < config.late_probability;
  return fate;
}

}  // namespace

struct SimulatedCamera::State {
  State(const Renderer& r, const std::vector<Throw>& t, const camera::TriggerTimeline& tl, std::int64_t epoch, const SceneConfig& s,
        const SimCameraConfig& cfg)
      : renderer(r), throws(t), timeline(tl), epoch_ns(epoch), scene(s), config(cfg),
        buffers(std::max<std::uint32_t>(cfg.queue_capacity, 1)),
        delivered(std::max<std::uint32_t>(cfg.queue_capacity, 1)),
        returned(2 * static_cast<std::size_t>(std::max<std::uint32_t>(cfg.queue_capacity, 1))) {
    info.name = "sim" + std::to_string(cfg.camera);
    if (cfg.camera >= 0 && cfg.camera < r.camera_count()) {
      info.sensor_width = r.camera(cfg.camera).calibration().image_width;
      info.sensor_height = r.camera(cfg.camera).calibration().image_height;
    }
    window_request.store(pack(SensorWindow{0, 0, info.sensor_width, info.sensor_height}));
    pending.reserve(delivered.capacity());
  }

  const Renderer& renderer;
  const std::vector<Throw>& throws;
  const camera::TriggerTimeline& timeline;  // when each trigger fires
  const std::int64_t epoch_ns;               // host time of scene time 0
  const SceneConfig scene;
  const SimCameraConfig config;
  camera::CameraInfo info;

  dartcatch::detail::SpscQueue<FrameBuffer> buffers;       // capture thread -> sensor
  dartcatch::detail::SpscQueue<CapturedFrame> delivered;   // sensor -> capture thread
  dartcatch::detail::SpscQueue<FrameBuffer> returned;      // sensor -> take_back_buffer: rejected / undelivered

  std::atomic<std::uint64_t> window_request{0};
  std::atomic<std::uint64_t> frames{0}, incomplete{0}, underruns{0}, sensor_drops{0}, window_changes{0},
      discarded_at_stop{0};
  std::atomic<std::int64_t> last_done{-1};
  std::atomic<bool> stop_requested{false};
  std::atomic<bool> running{false};
  std::atomic<std::uint32_t> delivery_word{0};  // bumped on every delivery and at the end
  camera::FrameHandler* handler = nullptr;       // set before start(); then read by the sensor only
  std::thread sensor;
  bool started = false;

  // Sensor thread only.
  struct Pending {
    std::int64_t due_ns;
    CapturedFrame frame;
    FrameBuffer buffer;
  };
  std::vector<Pending> pending;  // rendered, waiting for their transfer to end; capacity fixed
  SensorWindow window;
  std::int64_t decided_through = -1;  // every trigger up to here has a fate (delivered or pending)

  void run();
  bool sleep_until(std::int64_t target_ns);
  void deliver_due(std::int64_t now);
  void expose(std::int64_t seq, std::int64_t trigger_ns, std::int64_t exposure_start_ns);
  void publish_done();
  void finish();
};

void SimulatedCamera::State::publish_done() {
  std::int64_t done = decided_through;
  for (const Pending& p : pending) done = std::min(done, p.frame.trigger_sequence - 1);
  last_done.store(done, std::memory_order_release);
}

void SimulatedCamera::State::deliver_due(std::int64_t now) {
  bool any = false;
  for (std::size_t i = 0; i < pending.size();) {
    if (pending[i].due_ns > now) {
      ++i;
      continue;
    }
    CapturedFrame& f = pending[i].frame;
    // Complete when the frame is in memory and announced: never before the transfer ends, and
    // no earlier than this thread got here (a woken-up-late sensor thread is the camera being
    // late, not the pipeline).
    f.complete_ns = std::max(f.complete_ns, now);
    frames.fetch_add(1, std::memory_order_relaxed);
    if (f.status == FrameStatus::incomplete) incomplete.fetch_add(1, std::memory_order_relaxed);
    if (handler != nullptr) {
      handler->on_frame(f);
    } else {
      delivered.push(f);  // room was reserved when the buffer was taken
    }
    pending[i] = pending.back();
    pending.pop_back();
    any = true;
  }
  if (!any) return;
  publish_done();
  delivery_word.fetch_add(1, std::memory_order_release);
  futex_wake_all(delivery_word);
}

bool SimulatedCamera::State::sleep_until(std::int64_t target_ns) {
  for (;;) {
    const std::int64_t now = now_ns();
    deliver_due(now);
    if (stop_requested.load(std::memory_order_acquire)) return false;
    if (now >= target_ns) return true;
    std::int64_t wake = std::min(target_ns, now + kSleepSliceNs);
    for (const Pending& p : pending) wake = std::min(wake, p.due_ns);
    const timespec ts = dartcatch::detail::to_timespec(wake);
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
  }
}

void SimulatedCamera::State::expose(std::int64_t seq, std::int64_t trigger_ns, std::int64_t exposure_start) {
  const FrameFate fate = frame_fate(scene, config, seq);
  decided_through = seq;
  if (fate.dropped) {
    sensor_drops.fetch_add(1, std::memory_order_relaxed);
    publish_done();
    return;
  }
  // A buffer is taken only when its frame is sure to find room in the delivery queue, so no
  // buffer the camera holds is ever stranded.
  std::optional<FrameBuffer> buffer;
  if (delivered.free_slots() > pending.size()) buffer = buffers.pop();
  const auto bytes = static_cast<std::size_t>(window.width) * static_cast<std::size_t>(window.height);
  if (buffer && (buffer->data == nullptr || buffer->capacity < bytes)) {
    returned.push(*buffer);  // the owner gets it back after stop(); the frame is lost
    buffer.reset();
  }
  if (!buffer) {
    underruns.fetch_add(1, std::memory_order_relaxed);
    publish_done();
    return;
  }

  const Window w{window.x, window.y, window.width, window.height};
  renderer.render_into(buffer->data, window.width, config.camera, seq, exposure_start - epoch_ns,
                       scene.exposure_ns, w, throws);
  CapturedFrame frame;
  frame.buffer_id = buffer->id;
  frame.trigger_sequence = seq;
  frame.trigger_ns = trigger_ns;
  frame.exposure_start_ns = exposure_start;
  frame.exposure_ns = scene.exposure_ns;
  frame.window = window;
  frame.bytes = static_cast<std::uint32_t>(bytes);
  if (fate.incomplete) {
    // Packets stopped arriving at some row: from there on the buffer holds nothing valid.
    frame.status = FrameStatus::incomplete;
    const auto from_row = static_cast<std::size_t>(fate.lost_from * window.height);
    std::fill(buffer->data + from_row * static_cast<std::size_t>(window.width), buffer->data + bytes,
              std::uint8_t{0});
  }
  const std::int64_t transfer_ns =
      std::llround(static_cast<double>(bytes) * 8.0 / config.link_bits_per_s * 1e9);
  const std::int64_t on_time = std::max(exposure_start + scene.exposure_ns + transfer_ns, now_ns());
  frame.complete_ns = on_time + (fate.late ? std::max<std::int64_t>(config.late_ns, 0) : 0);
  pending.push_back({frame.complete_ns, frame, *buffer});
  publish_done();
}

void SimulatedCamera::State::run() {
  bool stopped = false;
  for (std::int64_t seq = config.first_sequence; config.last_sequence < 0 || seq <= config.last_sequence; ++seq) {
    const std::int64_t trigger = timeline.trigger_ns(seq);
    const std::int64_t exposure_start = exposure_start_ns(scene, config.camera, TriggerEvent{seq, trigger});
    if (!sleep_until(exposure_start)) {
      stopped = true;
      break;
    }
    // The window is latched when the exposure starts: a request made during an exposure applies
    // from the next one.
    const SensorWindow requested = unpack(window_request.load(std::memory_order_acquire));
    if (requested != window) {
      window = requested;
      window_changes.fetch_add(1, std::memory_order_relaxed);
    }
    if (!sleep_until(exposure_start + scene.exposure_ns)) {
      stopped = true;
      break;
    }
    expose(seq, trigger, exposure_start);
  }
  if (!stopped) {
    // A finite run: let the last transfers (late ones included) finish.
    std::int64_t last_due = 0;
    for (const Pending& p : pending) last_due = std::max(last_due, p.due_ns);
    sleep_until(last_due);
  }
  finish();
}

void SimulatedCamera::State::finish() {
  // Frames still in flight at stop() are never delivered: their buffers go back to the owner.
  for (const Pending& p : pending) returned.push(p.buffer);
  discarded_at_stop.fetch_add(pending.size(), std::memory_order_relaxed);
  pending.clear();
  publish_done();
  running.store(false, std::memory_order_release);
  delivery_word.fetch_add(1, std::memory_order_release);
  futex_wake_all(delivery_word);
}

SimulatedCamera::SimulatedCamera(const Renderer& renderer, const std::vector<Throw>& throws,
                                 const camera::TriggerTimeline& triggers, std::int64_t epoch_ns, const SceneConfig& scene,
                                 const SimCameraConfig& config)
    : state_(std::make_unique<State>(renderer, throws, triggers, epoch_ns, scene, config)) {}

SimulatedCamera::SimulatedCamera(const Renderer& renderer, const std::vector<Throw>& throws,
                                 const TriggerClock& clock, const SceneConfig& scene,
                                 const SimCameraConfig& config)
    : own_timeline_(std::make_unique<ClockTimeline>(clock)),
      state_(std::make_unique<State>(renderer, throws, *own_timeline_, clock.epoch_ns(), scene, config)) {}

SimulatedCamera::~SimulatedCamera() { stop(); }

const camera::CameraInfo& SimulatedCamera::info() const { return state_->info; }

Result<void> SimulatedCamera::start() {
  State& s = *state_;
  const std::string who = "sim camera " + s.info.name + ": ";
  if (s.started) return fail(who + "already started (a simulated camera runs once)");
  if (s.config.camera < 0 || s.config.camera >= s.renderer.camera_count())
    return fail(who + "camera index " + std::to_string(s.config.camera) + " not in the renderer's rig of " +
                std::to_string(s.renderer.camera_count()));
  if (s.info.sensor_width <= 0 || s.info.sensor_height <= 0 || s.info.sensor_width > 0xFFFF ||
      s.info.sensor_height > 0xFFFF)
    return fail(who + "sensor size must be 1..65535 pixels a side");
  if (!(s.config.link_bits_per_s > 0.0)) return fail(who + "link_bits_per_s must be positive");
  if (s.scene.exposure_ns < 0) return fail(who + "exposure_ns must not be negative");
  s.window = SensorWindow{0, 0, s.info.sensor_width, s.info.sensor_height};
  s.decided_through = s.config.first_sequence - 1;
  s.last_done.store(s.decided_through);
  s.stop_requested.store(false);
  s.running.store(true, std::memory_order_release);
  s.started = true;
  try {
    s.sensor = std::thread([&s] {
      pthread_setname_np(pthread_self(), ("sensor-" + s.info.name).substr(0, 15).c_str());
      // Wake at the frame times, not up to the default 50 us slack after them.
      prctl(PR_SET_TIMERSLACK, 1UL, 0UL, 0UL, 0UL);
      if (s.config.on_sensor_thread_start) s.config.on_sensor_thread_start();
      s.run();
    });
  } catch (const std::system_error& e) {
    s.running.store(false);
    return fail(who + "cannot start the sensor thread: " + e.what());
  }
  return {};
}

void SimulatedCamera::stop() {
  State& s = *state_;
  s.stop_requested.store(true, std::memory_order_release);
  if (s.sensor.joinable()) s.sensor.join();
}

void SimulatedCamera::set_frame_handler(camera::FrameHandler* handler) {
  if (!state_->started) state_->handler = handler;  // the sensor thread reads it unguarded
}

bool SimulatedCamera::queue_buffer(const FrameBuffer& buffer) { return state_->buffers.push(buffer); }

std::optional<CapturedFrame> SimulatedCamera::wait_frame(std::int64_t timeout_ns) {
  State& s = *state_;
  if (auto frame = s.delivered.pop()) return frame;
  if (timeout_ns <= 0) return std::nullopt;
  const std::int64_t deadline = now_ns() + timeout_ns;
  for (;;) {
    // Read the word before looking at the queue: a delivery after the look changes it, and the
    // futex then does not sleep.
    const std::uint32_t seen = s.delivery_word.load(std::memory_order_acquire);
    if (auto frame = s.delivered.pop()) return frame;
    if (!s.running.load(std::memory_order_acquire)) return s.delivered.pop();  // nothing more will come
    const std::int64_t left = deadline - now_ns();
    if (left <= 0) return std::nullopt;
    futex_wait(s.delivery_word, seen, left);
  }
}

std::optional<FrameBuffer> SimulatedCamera::take_back_buffer() {
  State& s = *state_;
  // While the sensor runs it is the buffers' only consumer.
  if (s.running.load(std::memory_order_acquire)) return std::nullopt;
  if (auto b = s.returned.pop()) return b;
  return s.buffers.pop();
}

bool SimulatedCamera::request_window(const SensorWindow& window) {
  State& s = *state_;
  if (s.info.sensor_width <= 0 || s.info.sensor_height <= 0) return false;
  s.window_request.store(pack(readout_window(window, s.info.sensor_width, s.info.sensor_height)),
                         std::memory_order_release);
  return true;
}

camera::CameraCounters SimulatedCamera::counters() const {
  const State& s = *state_;
  camera::CameraCounters c;
  c.frames = s.frames.load(std::memory_order_relaxed);
  c.incomplete = s.incomplete.load(std::memory_order_relaxed);
  c.underruns = s.underruns.load(std::memory_order_relaxed);
  c.sensor_drops = s.sensor_drops.load(std::memory_order_relaxed);
  c.discarded_at_stop = s.discarded_at_stop.load(std::memory_order_relaxed);
  c.window_changes = s.window_changes.load(std::memory_order_relaxed);
  return c;
}

std::int64_t SimulatedCamera::last_sequence_done() const {
  return state_->last_done.load(std::memory_order_acquire);
}

}  // namespace dartcatch::sim
