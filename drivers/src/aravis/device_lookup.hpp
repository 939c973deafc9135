#pragma once
// Finds a camera by Aravis device id, serial number or IP address (GigE Vision and USB3 Vision
// alike) and opens it. Aravis's device list is process-global, so look-ups are serialised.
#include <arv.h>

#include <string>
#include <vector>

#include "dartcatch/drivers/error.hpp"

namespace dartcatch::aravis::detail {

struct DeviceEntry {
  std::string id, model, serial, address, protocol, vendor;
};

std::vector<DeviceEntry> discover_devices();
// Opens the camera `wanted` names; the error lists what was found.
Result<ArvCamera*> open_device(const std::string& who, const std::string& wanted, std::string* device_id);

}  // namespace dartcatch::aravis::detail
