// AravisCamera: the camera::Camera methods. Set-up calls block; the per-frame ones
// (queue_buffer, wait_frame, request_window, counters) are wait-free apart from the futex
// that wait_frame sleeps on.
#include "dartcatch/drivers/aravis/aravis_camera.hpp"

#include <linux/futex.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <climits>
#include <ctime>
#include <system_error>

#include "aravis/camera_state.hpp"

namespace dartcatch::aravis {

namespace detail {

std::uint64_t pack(const SensorWindow& w) {
  auto field = [](int v) { return static_cast<std::uint64_t>(static_cast<std::uint16_t>(v)); };
  return field(w.x) | (field(w.y) << 16) | (field(w.width) << 32) | (field(w.height) << 48);
}

SensorWindow unpack(std::uint64_t bits) {
  auto field = [&](int shift) { return static_cast<int>((bits >> shift) & 0xFFFF); };
  return SensorWindow{field(0), field(16), field(32), field(48)};
}

std::int64_t now_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

std::int64_t monotonic_minus_realtime_ns() {
  timespec mono{}, real{};
  clock_gettime(CLOCK_MONOTONIC, &mono);
  clock_gettime(CLOCK_REALTIME, &real);
  return (static_cast<std::int64_t>(mono.tv_sec) - static_cast<std::int64_t>(real.tv_sec)) * 1'000'000'000 +
         (mono.tv_nsec - real.tv_nsec);
}

void futex_wait(std::atomic<std::uint32_t>& word, std::uint32_t expected, std::int64_t timeout_ns) {
  timespec rel{};
  const std::int64_t t = std::max<std::int64_t>(timeout_ns, 0);
  rel.tv_sec = static_cast<time_t>(t / 1'000'000'000);
  rel.tv_nsec = static_cast<long>(t % 1'000'000'000);
  syscall(SYS_futex, reinterpret_cast<std::uint32_t*>(&word), FUTEX_WAIT_PRIVATE, expected, &rel, nullptr, 0);
}

void futex_wake(std::atomic<std::uint32_t>& word) {
  syscall(SYS_futex, reinterpret_cast<std::uint32_t*>(&word), FUTEX_WAKE_PRIVATE, INT_MAX, nullptr, nullptr, 0);
}

}  // namespace detail

static_assert(sizeof(std::atomic<std::uint32_t>) == sizeof(std::uint32_t));

Result<std::unique_ptr<AravisCamera>> AravisCamera::open(const AravisCameraConfig& config) {
  auto state = std::make_unique<State>(config);
  State& s = *state;
  s.who = "camera " + config.name + " (" + (config.id.empty() ? std::string("no id") : config.id) + ")";
  s.info.name = config.name;
  if (config.max_buffers == 0 || config.max_buffers > 4096) return fail(s.who + ": max_buffers must be 1..4096");
  if (config.trigger && config.trigger_source == "Software" && config.timeline == nullptr) {
    return fail(s.who + ": trigger source Software needs a trigger timeline (the times to fire at)");
  }
  if (auto c = s.connect(); !c) return std::unexpected(c.error());
  return std::unique_ptr<AravisCamera>(new AravisCamera(std::move(state)));
}

AravisCamera::AravisCamera(std::unique_ptr<State> state) : state_(std::move(state)) {}

AravisCamera::~AravisCamera() {
  stop();
  State& s = *state_;
  s.disconnect();
  for (std::uint32_t id = 0; id < s.config.max_buffers; ++id) {
    if (s.slots[id].wrapper != nullptr) g_object_unref(s.slots[id].wrapper);
  }
}

const camera::CameraInfo& AravisCamera::info() const { return state_->info; }

Result<void> AravisCamera::start() {
  State& s = *state_;
  if (s.running.load()) return fail(s.who + ": already started");
  if (s.camera == nullptr) {
    if (auto c = s.connect(); !c) return c;
  }
  if (auto o = s.open_stream(); !o) return o;
  s.stop_requested.store(false);
  s.running.store(true);
  try {
    s.control = std::thread([&s] { s.control_loop(); });
    if (s.config.trigger && s.config.trigger_source == "Software") s.trigger = std::thread([&s] { s.trigger_loop(); });
  } catch (const std::system_error& e) {
    stop();
    return fail(s.who + ": cannot start the driver's threads: " + e.what());
  }
  return {};
}

void AravisCamera::stop() {
  State& s = *state_;
  s.stop_requested.store(true);
  detail::futex_wake(s.control_word);
  if (s.trigger.joinable()) s.trigger.join();
  if (s.control.joinable()) s.control.join();
  if (s.stream != nullptr) {
    const std::lock_guard lock(s.camera_mutex);
    s.close_stream(s.camera != nullptr);
  }
  // Buffers the stream still had are the caller's again through take_back_buffer.
  std::uint64_t in_flight = 0;
  for (std::uint32_t id = 0; id < s.config.max_buffers; ++id) in_flight += s.slots[id].where.load() == detail::kParked;
  (void)in_flight;
  s.running.store(false);
  s.delivery_word.fetch_add(1);
  detail::futex_wake(s.delivery_word);
}

void AravisCamera::set_frame_handler(camera::FrameHandler* handler) {
  if (!state_->running.load()) state_->handler = handler;
}

bool AravisCamera::queue_buffer(const camera::FrameBuffer& buffer) {
  State& s = *state_;
  if (buffer.id >= s.config.max_buffers || buffer.data == nullptr || buffer.capacity == 0) return false;
  detail::BufferSlot& slot = s.slots[buffer.id];
  const std::uint8_t where = slot.where.load(std::memory_order_acquire);
  if (where == detail::kParked || where == detail::kInStream) return false;  // already queued
  if (slot.wrapper == nullptr || slot.data != buffer.data || slot.capacity != buffer.capacity) {
    // First sight of this slot (start-up): wrap its memory once. user_data is the id.
    if (slot.wrapper != nullptr) g_object_unref(slot.wrapper);
    slot.wrapper = arv_buffer_new_full(buffer.capacity, buffer.data,
                                       reinterpret_cast<void*>(static_cast<std::uintptr_t>(buffer.id)), nullptr);
    slot.data = buffer.data;
    slot.capacity = buffer.capacity;
  }
  slot.where.store(detail::kParked, std::memory_order_release);
  s.pushers.fetch_add(1);
  if (s.stream_open.load()) s.push_slot(buffer.id);
  s.pushers.fetch_sub(1);
  return true;
}

std::optional<camera::CapturedFrame> AravisCamera::wait_frame(std::int64_t timeout_ns) {
  State& s = *state_;
  if (auto f = s.delivered.pop()) return f;
  if (timeout_ns <= 0) return std::nullopt;
  const std::int64_t deadline = detail::now_ns() + timeout_ns;
  for (;;) {
    const std::uint32_t seen = s.delivery_word.load(std::memory_order_acquire);
    if (auto f = s.delivered.pop()) return f;
    if (!s.running.load(std::memory_order_acquire)) return s.delivered.pop();
    const std::int64_t left = deadline - detail::now_ns();
    if (left <= 0) return std::nullopt;
    detail::futex_wait(s.delivery_word, seen, left);
  }
}

std::optional<camera::FrameBuffer> AravisCamera::take_back_buffer() {
  State& s = *state_;
  if (s.running.load()) return std::nullopt;
  for (std::uint32_t id = 0; id < s.config.max_buffers; ++id) {
    detail::BufferSlot& slot = s.slots[id];
    std::uint8_t parked = detail::kParked;
    if (slot.where.compare_exchange_strong(parked, detail::kCaller)) {
      s.discarded.fetch_add(0);
      return camera::FrameBuffer{slot.data, slot.capacity, id};
    }
  }
  return std::nullopt;
}

bool AravisCamera::request_window(const SensorWindow& window) {
  State& s = *state_;
  const int sw = s.info.sensor_width, sh = s.info.sensor_height;
  if (sw <= 0 || sh <= 0) return false;
  SensorWindow w{0, 0, sw, sh};
  if (!window.empty()) {
    // Keep the size (a size change costs a stop/start), moving the window inside the sensor
    // instead of clipping it; offsets down to the camera's step, sizes up to theirs.
    auto round_up = [](int v, int step) { return (v + step - 1) / step * step; };
    w.width = std::min(round_up(window.width, s.width_step), sw);
    w.height = std::min(round_up(window.height, s.height_step), sh);
    w.x = std::clamp(window.x, 0, sw - w.width) / s.offset_step_x * s.offset_step_x;
    w.y = std::clamp(window.y, 0, sh - w.height) / s.offset_step_y * s.offset_step_y;
  }
  s.window_request.store(detail::pack(w), std::memory_order_release);
  s.control_word.fetch_add(1, std::memory_order_release);
  detail::futex_wake(s.control_word);
  return true;
}

camera::CameraCounters AravisCamera::counters() const {
  const State& s = *state_;
  camera::CameraCounters c;
  c.frames = s.frames.load(std::memory_order_relaxed);
  c.incomplete = s.incomplete.load(std::memory_order_relaxed);
  c.underruns = s.underruns.load(std::memory_order_relaxed);
  c.sensor_drops = s.sensor_drops.load(std::memory_order_relaxed);
  c.window_changes = s.window_changes.load(std::memory_order_relaxed);
  c.discarded_at_stop = s.discarded.load(std::memory_order_relaxed);
  c.incomplete_missing_packets = s.status_missing_packets.load(std::memory_order_relaxed);
  c.incomplete_timeouts = s.status_timeout.load(std::memory_order_relaxed);
  c.missing_packets = std::max(s.missing_packets.load(std::memory_order_relaxed), s.missing_packets_base.load(std::memory_order_relaxed));
  c.resent_packets = std::max(s.resent_packets.load(std::memory_order_relaxed), s.resent_base.load(std::memory_order_relaxed));
  c.underrun_packets = s.underrun_packets.load(std::memory_order_relaxed);
  c.control_lost = s.control_lost_count.load(std::memory_order_relaxed);
  c.reconnects = s.reconnects.load(std::memory_order_relaxed);
  return c;
}

AravisHealth AravisCamera::health() const {
  const State& s = *state_;
  AravisHealth h;
  h.connected = s.connected.load();
  h.control_lost = s.control_lost_count.load();
  h.reconnects = s.reconnects.load();
  h.missing_packets = std::max(s.missing_packets.load(), s.missing_packets_base.load());
  h.timeouts = s.timeouts_base.load();
  h.resent_packets = std::max(s.resent_packets.load(), s.resent_base.load());
  h.status_missing_packets = s.status_missing_packets.load();
  h.status_timeout = s.status_timeout.load();
  h.status_other = s.status_other.load();
  h.unplaced = s.frames_unplaced.load();
  h.underrun_packets = s.underrun_packets.load();
  h.triggers_sent = s.triggers_sent.load();
  h.triggers_skipped = s.triggers_skipped.load();
  h.timestamps_locked = s.timestamps_locked.load();
  h.clock_offset_ns = s.clock_offset.load();
  return h;
}

std::int64_t AravisCamera::last_sequence_done() const { return state_->last_done.load(std::memory_order_acquire); }
int AravisCamera::origin_x() const { return state_->origin_x; }
int AravisCamera::origin_y() const { return state_->origin_y; }

}  // namespace dartcatch::aravis
