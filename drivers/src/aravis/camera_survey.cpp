#include "dartcatch/drivers/aravis/camera_survey.hpp"

#include <arv.h>

#include <algorithm>

#include "aravis/device_lookup.hpp"
#include "aravis/features.hpp"
#include "aravis/glib_util.hpp"

namespace dartcatch::aravis {

namespace {

std::string join(const std::vector<std::string>& items) {
  std::string out;
  for (const auto& item : items) out += (out.empty() ? "" : ", ") + item;
  return out;
}

bool contains(const std::vector<std::string>& items, const std::string& item) {
  return std::find(items.begin(), items.end(), item) != items.end();
}

// One feature, or the first of alternatives ("ExposureTime" or the older "ExposureTimeAbs").
FeatureCheck alternatives(const detail::Features& f, const std::vector<const char*>& names, bool required) {
  FeatureCheck c;
  for (const char* n : names) c.feature += (c.feature.empty() ? "" : "|") + std::string(n);
  c.required = required;
  const std::string found = f.first_of(names);
  c.present = !found.empty();
  c.detail = c.present ? (names.size() > 1 ? found : std::string()) : "missing";
  return c;
}

// An enumeration that must offer one of `wanted` entries (empty: any).
FeatureCheck enumeration(const detail::Features& f, const char* name, const std::vector<std::string>& wanted,
                         bool required) {
  FeatureCheck c;
  c.feature = name;
  c.required = required;
  if (!f.has(name)) {
    c.detail = "missing";
    return c;
  }
  const std::vector<std::string> entries = f.entries(name);
  c.present = wanted.empty() || std::any_of(wanted.begin(), wanted.end(), [&](const auto& w) { return contains(entries, w); });
  c.detail = join(entries);
  if (!c.present) c.detail = "has " + c.detail + "; needs one of " + join(wanted);
  return c;
}

std::vector<FeatureCheck> check_features(ArvCamera* camera, const std::string& who, bool gv) {
  const detail::Features f(camera, who);
  std::vector<FeatureCheck> out;
  out.push_back(enumeration(f, "PixelFormat", {"BayerRG8", "BayerGR8", "BayerGB8", "BayerBG8"}, true));
  for (const char* name : {"Width", "Height", "OffsetX", "OffsetY"}) out.push_back(alternatives(f, {name}, true));
  out.push_back(enumeration(f, "TriggerSelector", {"FrameStart"}, true));
  out.push_back(enumeration(f, "TriggerMode", {"On"}, true));
  out.push_back(enumeration(f, "TriggerSource", {}, true));
  out.push_back(enumeration(f, "TriggerActivation", {}, false));
  out.push_back(alternatives(f, {"TriggerSoftware"}, false));
  out.push_back(alternatives(f, {"ExposureTime", "ExposureTimeAbs"}, true));
  out.push_back(alternatives(f, {"Gain", "GainRaw"}, true));
  out.push_back(alternatives(f, {"AcquisitionFrameRate"}, false));
  if (gv) {
    out.push_back(alternatives(f, {"GevSCPSPacketSize"}, false));
    out.push_back(alternatives(f, {"GevTimestampTickFrequency"}, false));
  }
  return out;
}

CameraSurvey survey_one(CameraSurvey s, const std::string& open_as) {
  const std::string who = "camera " + (s.id.empty() ? open_as : s.id);
  std::string device_id;
  auto opened = detail::open_device(who, open_as, &device_id);
  if (!opened) {
    s.open_error = opened.error().message;
    return s;
  }
  ArvCamera* camera = *opened;
  s.opened = true;
  if (s.id.empty()) s.id = device_id;
  GError* e = nullptr;
  auto text = [&](const char* value) {
    detail::take_message(e);
    return value != nullptr ? std::string(value) : std::string();
  };
  if (s.vendor.empty()) s.vendor = text(arv_camera_get_vendor_name(camera, &e));
  if (s.model.empty()) s.model = text(arv_camera_get_model_name(camera, &e));
  if (s.serial.empty()) s.serial = text(arv_camera_get_device_serial_number(camera, &e));
  const bool gv = arv_camera_is_gv_device(camera) != FALSE;
  if (s.protocol.empty()) s.protocol = gv ? "GigEVision" : "USB3Vision";
  if (s.address.empty()) s.address = open_as;
  s.features = check_features(camera, who, gv);
  g_object_unref(camera);
  return s;
}

}  // namespace

bool CameraSurvey::usable() const {
  return opened && std::all_of(features.begin(), features.end(), [](const FeatureCheck& f) { return f.present || !f.required; });
}

std::vector<CameraSurvey> survey_cameras(const std::string& only) {
  std::vector<CameraSurvey> out;
  for (const detail::DeviceEntry& d : detail::discover_devices()) {
    if (!only.empty() && d.id != only && d.serial != only && d.address != only) continue;
    CameraSurvey s;
    s.id = d.id;
    s.vendor = d.vendor;
    s.model = d.model;
    s.serial = d.serial;
    s.address = d.address;
    s.protocol = d.protocol;
    out.push_back(survey_one(std::move(s), d.id));
  }
  if (!only.empty() && out.empty()) out.push_back(survey_one(CameraSurvey{}, only));
  return out;
}

}  // namespace dartcatch::aravis
