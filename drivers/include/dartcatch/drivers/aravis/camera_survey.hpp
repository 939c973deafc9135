#pragma once
// What `dartcatch cameras` shows: every camera Aravis finds (GigE Vision discovery, USB3
// Vision enumeration), and for each whether it has the features the pipeline needs
// (docs/cameras.md, "dartcatch cameras"). Set-up code: blocks on the network.
#include <string>
#include <vector>

namespace dartcatch::aravis {

struct FeatureCheck {
  std::string feature;   // "TriggerSource", "ExposureTime|ExposureTimeAbs", ...
  bool required = true;  // the driver refuses a camera without it
  bool present = false;
  std::string detail;    // enumeration entries, the name found, or why it is missing
};

struct CameraSurvey {
  std::string id, vendor, model, serial, address, protocol;
  bool opened = false;
  std::string open_error;  // when it could not be opened (busy, unreachable)
  std::vector<FeatureCheck> features;
  bool usable() const;     // opened, and every required feature present
};

// Discovers the cameras; with `only` set, surveys just the camera it names (device id, serial
// or address; also one that discovery does not reach, opened by address).
std::vector<CameraSurvey> survey_cameras(const std::string& only = "");

}  // namespace dartcatch::aravis
