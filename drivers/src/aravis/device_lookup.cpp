#include "aravis/device_lookup.hpp"

#include <mutex>

#include "aravis/glib_util.hpp"

namespace dartcatch::aravis::detail {

namespace {

std::mutex& list_mutex() {
  static std::mutex m;
  return m;
}

std::string text(const char* s) { return s != nullptr ? std::string(s) : std::string(); }

}  // namespace

std::vector<DeviceEntry> discover_devices() {
  const std::lock_guard lock(list_mutex());
  arv_update_device_list();
  std::vector<DeviceEntry> out;
  for (unsigned i = 0; i < arv_get_n_devices(); ++i) {
    out.push_back({text(arv_get_device_id(i)), text(arv_get_device_model(i)), text(arv_get_device_serial_nbr(i)),
                   text(arv_get_device_address(i)), text(arv_get_device_protocol(i)), text(arv_get_device_vendor(i))});
  }
  return out;
}

Result<ArvCamera*> open_device(const std::string& who, const std::string& wanted, std::string* device_id) {
  if (wanted.empty()) return fail(who + ": no camera id given (an Aravis device id, serial number or address)");
  // A device id or an IP address opens directly, without a discovery round.
  GError* e = nullptr;
  ArvCamera* camera = arv_camera_new(wanted.c_str(), &e);
  const std::string direct_error = take_message(e);
  if (camera != nullptr) {
    if (device_id != nullptr) *device_id = wanted;
    return camera;
  }
  const std::vector<DeviceEntry> found = discover_devices();
  for (const DeviceEntry& d : found) {
    if (d.serial != wanted && d.id != wanted && d.address != wanted) continue;
    camera = arv_camera_new(d.id.c_str(), &e);
    if (camera == nullptr) return fail(who + ": found '" + wanted + "' as " + d.id + " but cannot open it: " + take_message(e));
    if (device_id != nullptr) *device_id = d.id;
    return camera;
  }
  std::string list;
  for (const DeviceEntry& d : found) list += (list.empty() ? "" : "; ") + d.id + " (serial " + d.serial + ", " + d.address + ")";
  return fail(who + ": no camera with id, serial or address '" + wanted + "' (" + direct_error + "; found: " +
              (list.empty() ? std::string("none") : list) + ")");
}

}  // namespace dartcatch::aravis::detail
