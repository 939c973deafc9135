// Opening, configuring and closing the camera and its stream (set-up work: blocks on the
// network; called from open(), start(), stop() and the control thread).
#include <pthread.h>
#include <sched.h>

#include <algorithm>
#include <numeric>
#include <thread>

#include "aravis/camera_state.hpp"
#include "aravis/device_lookup.hpp"
#include "aravis/features.hpp"
#include "aravis/glib_util.hpp"

namespace dartcatch::aravis {

namespace {

using detail::Features;

void stream_callback(void* user_data, ArvStreamCallbackType type, ArvBuffer* buffer) {
  auto* s = static_cast<AravisCamera::State*>(user_data);
  if (type == ARV_STREAM_CALLBACK_TYPE_INIT) {
    if (s->config.on_stream_thread_start) s->config.on_stream_thread_start();
    if (s->config.stream_priority > 0) {
      sched_param param{};
      param.sched_priority = s->config.stream_priority;
      if (pthread_setschedparam(pthread_self(), SCHED_FIFO, &param) != 0) s->realtime_refused.store(true);
    }
    return;
  }
  if (type == ARV_STREAM_CALLBACK_TYPE_BUFFER_DONE && buffer != nullptr) s->on_buffer_done(buffer);
}

void on_control_lost(ArvDevice*, gpointer user_data) {
  auto* s = static_cast<AravisCamera::State*>(user_data);
  s->control_lost.store(true);
  detail::futex_wake(s->control_word);
}

// The camera-side origin of the sensor the detector sees: where the first R pixel is.
Result<void> bayer_origin(const std::string& format, int& ox, int& oy) {
  if (format == "BayerRG8") { ox = 0; oy = 0; return {}; }
  if (format == "BayerGR8") { ox = 1; oy = 0; return {}; }
  if (format == "BayerGB8") { ox = 0; oy = 1; return {}; }
  if (format == "BayerBG8") { ox = 1; oy = 1; return {}; }
  return fail("pixel format '" + format + "' is not an 8-bit Bayer format (BayerRG8, BayerGR8, BayerGB8, BayerBG8)");
}

Result<void> configure(AravisCamera::State& s) {
  const AravisCameraConfig& c = s.config;
  const Features f(s.camera, s.who);
  if (auto origin = bayer_origin(c.pixel_format, s.origin_x, s.origin_y); !origin) return f.error("PixelFormat", origin.error().message);
  if (auto r = f.set_enum("PixelFormat", c.pixel_format); !r) return r;
  for (const char* needed : {"Width", "Height", "OffsetX", "OffsetY"}) {
    if (!f.has(needed)) return f.error(needed, "not available on this camera (the ROI readout needs it)");
  }
  if (f.has("AcquisitionMode")) {
    if (auto r = f.set_enum("AcquisitionMode", "Continuous"); !r) return r;
  }

  // The sensor part the cell uses, and the increments windows must respect.
  std::int64_t lo = 0, w_max = 0, h_max = 0;
  GError* e = nullptr;
  // Offsets 0 first, so Width/Height reach their maxima.
  arv_camera_set_integer(s.camera, "OffsetX", 0, &e);
  if (e == nullptr) arv_camera_set_integer(s.camera, "OffsetY", 0, &e);
  if (e != nullptr) return f.error("OffsetX", "cannot set 0: " + detail::take_message(e));
  if (auto r = f.integer_bounds("Width", lo, w_max); !r) return r;
  if (auto r = f.integer_bounds("Height", lo, h_max); !r) return r;
  const std::int64_t usable_w = w_max - s.origin_x, usable_h = h_max - s.origin_y;
  const int width = c.width > 0 ? c.width : static_cast<int>(usable_w);
  const int height = c.height > 0 ? c.height : static_cast<int>(usable_h);
  if (width < 1 || width > usable_w) return f.error("Width", std::to_string(width) + " is out of range 1.." + std::to_string(usable_w));
  if (height < 1 || height > usable_h) return f.error("Height", std::to_string(height) + " is out of range 1.." + std::to_string(usable_h));
  s.info.sensor_width = width;
  s.info.sensor_height = height;
  auto step = [&](const char* feature) {
    GError* err = nullptr;
    const gint64 inc = arv_camera_get_integer_increment(s.camera, feature, &err);
    detail::take_message(err);
    return static_cast<int>(std::max<gint64>(inc, 1));
  };
  s.width_step = step("Width");
  s.height_step = step("Height");
  // Offsets stay even on our side (the detector's phase); the camera's increment on top.
  s.offset_step_x = std::lcm(2, step("OffsetX"));
  s.offset_step_y = std::lcm(2, step("OffsetY"));
  if ((s.origin_x % step("OffsetX")) != 0 || (s.origin_y % step("OffsetY")) != 0) {
    return f.error("OffsetX", c.pixel_format + " needs an odd offset to put R first, but the camera moves offsets in steps of " +
                                  std::to_string(step("OffsetX")) + "x" + std::to_string(step("OffsetY")) + "; use BayerRG8 if it has it");
  }

  if (c.trigger) {
    if (auto r = f.set_enum("TriggerSelector", "FrameStart"); !r) return r;
    if (auto r = f.set_enum("TriggerMode", "On"); !r) return r;
    if (auto r = f.set_enum("TriggerSource", c.trigger_source); !r) return r;
    if (!c.trigger_activation.empty()) {
      if (auto r = f.set_enum("TriggerActivation", c.trigger_activation); !r) return r;
    }
    if (c.trigger_source == "Software" && !f.has("TriggerSoftware")) return f.error("TriggerSoftware", "not available on this camera");
  } else if (f.has("TriggerMode")) {
    if (f.has("TriggerSelector")) {
      if (auto r = f.set_enum("TriggerSelector", "FrameStart"); !r) return r;
    }
    if (auto r = f.set_enum("TriggerMode", "Off"); !r) return r;
  }

  s.exposure_feature = f.first_of({"ExposureTime", "ExposureTimeAbs"});
  if (s.exposure_feature.empty()) return f.error("ExposureTime", "not available on this camera (nor ExposureTimeAbs)");
  if (f.has("ExposureAuto")) {
    if (auto r = f.set_enum("ExposureAuto", "Off"); !r) return r;
  }
  if (auto r = f.set_float(s.exposure_feature.c_str(), c.exposure_us, " us"); !r) return r;

  s.gain_feature = f.first_of({"Gain", "GainRaw"});
  if (s.gain_feature.empty()) return f.error("Gain", "not available on this camera (nor GainRaw)");
  if (s.gain_feature == "Gain") {
    if (auto r = f.set_float("Gain", c.gain); !r) return r;
  } else {
    if (c.gain != static_cast<double>(static_cast<std::int64_t>(c.gain))) return f.error("GainRaw", "takes whole numbers, got " + std::to_string(c.gain));
    if (auto r = f.set_integer("GainRaw", static_cast<std::int64_t>(c.gain)); !r) return r;
  }

  if (c.frame_rate > 0.0) {
    if (f.has("AcquisitionFrameRateEnable")) {
      if (auto r = f.set_boolean("AcquisitionFrameRateEnable", true); !r) return r;
    }
    if (auto r = f.set_float("AcquisitionFrameRate", c.frame_rate, " Hz"); !r) return r;
  }
  s.is_gv = arv_camera_is_gv_device(s.camera) != FALSE;
  if (c.packet_size > 0) {
    if (!s.is_gv) return f.error("GevSCPSPacketSize", "packet size is a GigE Vision setting; this camera is not GigE");
    if (auto r = f.set_integer("GevSCPSPacketSize", c.packet_size); !r) return r;
  }
  s.ns_per_tick = 1.0;
  if (s.is_gv && f.has("GevTimestampTickFrequency")) {
    if (auto hz = f.get_integer("GevTimestampTickFrequency"); hz && *hz > 0) s.ns_per_tick = 1e9 / static_cast<double>(*hz);
  }
  return {};
}

}  // namespace

Result<void> AravisCamera::State::connect() {
  auto opened = detail::open_device(who, config.id, &device_id);
  if (!opened) return std::unexpected(opened.error());
  camera = *opened;
  const char* model = arv_camera_get_model_name(camera, nullptr);
  const char* serial = arv_camera_get_device_serial_number(camera, nullptr);
  info.name = config.name + " (" + (model != nullptr ? model : "?") + " " + (serial != nullptr ? serial : device_id) + ")";
  if (auto r = configure(*this); !r) {
    disconnect();
    return r;
  }
  const SensorWindow applied = detail::unpack(window_applied.load());
  const SensorWindow full{0, 0, info.sensor_width, info.sensor_height};
  if (auto r = apply_region(applied.empty() ? full : applied, false); !r) {
    disconnect();
    return r;
  }
  lost_signal = g_signal_connect(arv_camera_get_device(camera), "control-lost", G_CALLBACK(on_control_lost), this);
  return {};
}

Result<void> AravisCamera::State::apply_region(const SensorWindow& w, bool restart) {
  GError* e = nullptr;
  const SensorWindow cur = detail::unpack(window_applied.load());
  const bool same_size = cur.width == w.width && cur.height == w.height && !cur.empty();
  const Features f(camera, who);
  if (same_size) {
    arv_camera_set_integer(camera, "OffsetX", w.x + origin_x, &e);
    if (e == nullptr) arv_camera_set_integer(camera, "OffsetY", w.y + origin_y, &e);
  } else {
    if (restart) arv_camera_stop_acquisition(camera, &e);
    // Offsets down first (never both the old offset and the new size), then size, then offsets.
    if (e == nullptr) arv_camera_set_integer(camera, "OffsetX", std::min(cur.x, w.x) + origin_x, &e);
    if (e == nullptr) arv_camera_set_integer(camera, "OffsetY", std::min(cur.y, w.y) + origin_y, &e);
    if (e == nullptr) arv_camera_set_integer(camera, "Width", w.width, &e);
    if (e == nullptr) arv_camera_set_integer(camera, "Height", w.height, &e);
    if (e == nullptr) arv_camera_set_integer(camera, "OffsetX", w.x + origin_x, &e);
    if (e == nullptr) arv_camera_set_integer(camera, "OffsetY", w.y + origin_y, &e);
    if (restart) {
      GError* e2 = nullptr;
      arv_camera_start_acquisition(camera, &e2);  // even after a failed write: keep streaming
      if (e == nullptr) e = e2; else g_clear_error(&e2);
    }
  }
  if (e != nullptr) {
    return f.error("OffsetX", "window " + std::to_string(w.x) + "," + std::to_string(w.y) + " " + std::to_string(w.width) +
                                  "x" + std::to_string(w.height) + " not applied: " + detail::take_message(e));
  }
  window_applied.store(detail::pack(w));
  return {};
}

bool AravisCamera::State::push_slot(std::uint32_t id) {
  detail::BufferSlot& slot = slots[id];
  std::uint8_t expected = detail::kParked;
  if (!slot.where.compare_exchange_strong(expected, detail::kInStream)) return false;
  arv_buffer_set_timestamp(slot.wrapper, 0);  // 0 after delivery: the leader never came
  g_object_ref(slot.wrapper);                 // the stream's reference
  arv_stream_push_buffer(stream, slot.wrapper);
  return true;
}

void AravisCamera::State::push_parked() {
  for (std::uint32_t id = 0; id < config.max_buffers; ++id) {
    if (slots[id].wrapper != nullptr) push_slot(id);
  }
}

Result<void> AravisCamera::State::open_stream() {
  if (is_gv && !config.packet_socket) arv_camera_gv_set_stream_options(camera, ARV_GV_STREAM_OPTION_PACKET_SOCKET_DISABLED);
  mapper.reset();
  last_sequence = -1;
  underruns_at_last_frame = 0;
  GError* e = nullptr;
  stream = arv_camera_create_stream(camera, stream_callback, this, &e);
  if (stream == nullptr) return fail(who + ": cannot create the stream: " + detail::take_message(e));
  if (ARV_IS_GV_STREAM(stream)) {
    g_object_set(stream, "packet-resend", config.packet_resend ? ARV_GV_STREAM_PACKET_RESEND_ALWAYS : ARV_GV_STREAM_PACKET_RESEND_NEVER,
                 "frame-retention", static_cast<guint>(std::max<std::int64_t>(config.frame_retention_ns / 1000, 1000)), nullptr);
    if (config.socket_buffer_bytes > 0) {
      // Room for several frames: a receive thread kept off the CPU for a moment must not
      // cost packets (the kernel caps it at net.core.rmem_max).
      g_object_set(stream, "socket-buffer", ARV_GV_STREAM_SOCKET_BUFFER_FIXED, "socket-buffer-size",
                   static_cast<gint>(config.socket_buffer_bytes), nullptr);
    }
  }
  push_parked();
  stream_open.store(true);
  while (pushers.load() != 0) std::this_thread::yield();
  push_parked();  // what callers parked while the gate was opening
  arv_camera_start_acquisition(camera, &e);
  if (e != nullptr) {
    const std::string message = detail::take_message(e);
    close_stream(false);
    return fail(who + ": AcquisitionStart failed: " + message);
  }
  connected.store(true);
  return {};
}

void AravisCamera::State::close_stream(bool camera_answers) {
  stream_open.store(false);
  while (pushers.load() != 0) std::this_thread::yield();
  if (stream == nullptr) return;
  if (camera_answers && camera != nullptr) {
    GError* e = nullptr;
    arv_camera_stop_acquisition(camera, &e);
    detail::take_message(e);
  }
  guint64 completed = 0, failures = 0, under = 0, resent = 0, missing = 0;
  arv_stream_get_statistics(stream, &completed, &failures, &under);
  if (ARV_IS_GV_STREAM(stream)) arv_gv_stream_get_statistics(ARV_GV_STREAM(stream), &resent, &missing);
  const guint64 timeouts = arv_stream_get_info_uint64_by_name(stream, "n_timeouts");
  missing_packets_base.fetch_add(missing);
  resent_base.fetch_add(resent);
  timeouts_base.fetch_add(timeouts);
  underruns_base.fetch_add(under);
  // Joins Aravis's stream thread; buffers still in its queues lose the stream's reference.
  g_object_unref(stream);
  stream = nullptr;
  std::uint64_t lost = 0;
  for (std::uint32_t id = 0; id < config.max_buffers; ++id) {
    std::uint8_t in = detail::kInStream;
    if (slots[id].where.compare_exchange_strong(in, detail::kParked)) ++lost;
  }
  (void)lost;
  connected.store(false);
}

void AravisCamera::State::disconnect() {
  if (camera == nullptr) return;
  if (lost_signal != 0) g_signal_handler_disconnect(arv_camera_get_device(camera), lost_signal);
  lost_signal = 0;
  g_object_unref(camera);
  camera = nullptr;
}

}  // namespace dartcatch::aravis
