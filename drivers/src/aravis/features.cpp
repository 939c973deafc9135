#include "aravis/features.hpp"

#include <charconv>
#include <cmath>

#include "aravis/glib_util.hpp"

namespace dartcatch::aravis::detail {

namespace {

std::string number(double v) {
  char buffer[32];
  const auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, v);
  return ec == std::errc{} ? std::string(buffer, end) : std::string("?");
}

std::string join(const std::vector<std::string>& items) {
  std::string out;
  for (const auto& item : items) out += (out.empty() ? "" : ", ") + item;
  return out.empty() ? std::string("none") : out;
}

}  // namespace

std::unexpected<Error> Features::error(const char* feature, const std::string& what) const {
  return fail(who_ + ": feature " + feature + ": " + what);
}

bool Features::has(const char* feature) const {
  GError* e = nullptr;
  const bool available = arv_camera_is_feature_available(camera_, feature, &e) != FALSE;
  return e == nullptr ? available : (take_message(e), false);
}

std::string Features::first_of(const std::vector<const char*>& candidates) const {
  for (const char* name : candidates) {
    if (has(name)) return name;
  }
  return {};
}

std::vector<std::string> Features::entries(const char* feature) const {
  std::vector<std::string> out;
  GError* e = nullptr;
  guint n = 0;
  const char** values = arv_camera_dup_available_enumerations_as_strings(camera_, feature, &n, &e);
  take_message(e);
  for (guint i = 0; values != nullptr && i < n; ++i) out.emplace_back(values[i]);
  g_free(values);
  return out;
}

Result<void> Features::set_enum(const char* feature, const std::string& value) const {
  if (!has(feature)) return error(feature, "not available on this camera");
  const auto known = entries(feature);
  bool found = false;
  for (const auto& k : known) found = found || k == value;
  if (!found) return error(feature, "has no entry '" + value + "' (available: " + join(known) + ")");
  GError* e = nullptr;
  arv_camera_set_string(camera_, feature, value.c_str(), &e);
  if (e != nullptr) return error(feature, "cannot set '" + value + "': " + take_message(e));
  return {};
}

Result<void> Features::set_float(const char* feature, double value, const char* unit) const {
  if (!has(feature)) return error(feature, "not available on this camera");
  GError* e = nullptr;
  double lo = 0.0, hi = 0.0;
  arv_camera_get_float_bounds(camera_, feature, &lo, &hi, &e);
  if (e != nullptr) return error(feature, "cannot read its range: " + take_message(e));
  if (!std::isfinite(value) || value < lo || value > hi) {
    return error(feature, number(value) + unit + " is out of range " + number(lo) + ".." + number(hi) + unit);
  }
  arv_camera_set_float(camera_, feature, value, &e);
  if (e != nullptr) return error(feature, "cannot set " + number(value) + unit + ": " + take_message(e));
  return {};
}

Result<void> Features::integer_bounds(const char* feature, std::int64_t& lo, std::int64_t& hi) const {
  if (!has(feature)) return error(feature, "not available on this camera");
  GError* e = nullptr;
  gint64 l = 0, h = 0;
  arv_camera_get_integer_bounds(camera_, feature, &l, &h, &e);
  if (e != nullptr) return error(feature, "cannot read its range: " + take_message(e));
  lo = l;
  hi = h;
  return {};
}

Result<void> Features::set_integer(const char* feature, std::int64_t value) const {
  std::int64_t lo = 0, hi = 0;
  if (auto bounds = integer_bounds(feature, lo, hi); !bounds) return bounds;
  if (value < lo || value > hi) {
    return error(feature, std::to_string(value) + " is out of range " + std::to_string(lo) + ".." + std::to_string(hi));
  }
  GError* e = nullptr;
  arv_camera_set_integer(camera_, feature, value, &e);
  if (e != nullptr) return error(feature, "cannot set " + std::to_string(value) + ": " + take_message(e));
  return {};
}

Result<void> Features::set_boolean(const char* feature, bool value) const {
  if (!has(feature)) return error(feature, "not available on this camera");
  GError* e = nullptr;
  arv_camera_set_boolean(camera_, feature, value ? TRUE : FALSE, &e);
  if (e != nullptr) return error(feature, "cannot set: " + take_message(e));
  return {};
}

Result<void> Features::execute(const char* feature) const {
  if (!has(feature)) return error(feature, "not available on this camera");
  GError* e = nullptr;
  arv_camera_execute_command(camera_, feature, &e);
  if (e != nullptr) return error(feature, "command failed: " + take_message(e));
  return {};
}

Result<std::int64_t> Features::get_integer(const char* feature) const {
  if (!has(feature)) return error(feature, "not available on this camera");
  GError* e = nullptr;
  const gint64 v = arv_camera_get_integer(camera_, feature, &e);
  if (e != nullptr) return error(feature, "cannot read: " + take_message(e));
  return static_cast<std::int64_t>(v);
}

}  // namespace dartcatch::aravis::detail
