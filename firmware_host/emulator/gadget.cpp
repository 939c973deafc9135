#include "gadget.hpp"

#include <endian.h>
#include <fcntl.h>
#include <linux/usb/ch9.h>
#include <linux/usb/functionfs.h>
#include <sys/mount.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <vector>

#include "dartcatch/firmware_host/protocol/constants.hpp"

namespace dartcatch::firmware_host::emulator {
namespace {

namespace fs = std::filesystem;
namespace proto = dartcatch::firmware_host::protocol;

const char* kConfigfs = "/sys/kernel/config";
const char* kInterfaceName = "dartcatch trigger";

bool write_text(const std::string& path, const std::string& text, std::string& error) {
  std::ofstream f(path);
  f << text;
  f.flush();
  if (!f) {
    error = "cannot write '" + text + "' to " + path + ": " + std::strerror(errno);
    return false;
  }
  return true;
}

bool make_dir(const std::string& path, std::string& error) {
  if (::mkdir(path.c_str(), 0755) == 0 || errno == EEXIST) return true;
  error = "cannot create " + path + ": " + std::strerror(errno);
  return false;
}

std::string hex4(unsigned v) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "0x%04x", v);
  return buf;
}

struct __attribute__((packed)) SpeedDescriptors {
  usb_interface_descriptor intf;
  usb_endpoint_descriptor_no_audio in;
};

struct __attribute__((packed)) Descriptors {
  usb_functionfs_descs_head_v2 header;
  __le32 fs_count;
  __le32 hs_count;
  SpeedDescriptors fs;
  SpeedDescriptors hs;
};

SpeedDescriptors speed(std::uint16_t max_packet) {
  SpeedDescriptors d{};
  d.intf.bLength = USB_DT_INTERFACE_SIZE;
  d.intf.bDescriptorType = USB_DT_INTERFACE;
  d.intf.bInterfaceNumber = 0;
  d.intf.bNumEndpoints = 1;
  d.intf.bInterfaceClass = proto::kInterfaceClass;
  d.intf.bInterfaceSubClass = proto::kInterfaceSubClass;
  d.intf.bInterfaceProtocol = proto::kInterfaceProtocol;
  d.intf.iInterface = 1;
  d.in.bLength = USB_DT_ENDPOINT_SIZE;
  d.in.bDescriptorType = USB_DT_ENDPOINT;
  d.in.bEndpointAddress = 1 | USB_DIR_IN;  // the UDC may renumber it: hosts read the descriptor
  d.in.bmAttributes = USB_ENDPOINT_XFER_BULK;
  d.in.wMaxPacketSize = htole16(max_packet);
  return d;
}

std::vector<char> strings_blob() {
  const std::size_t text = std::strlen(kInterfaceName) + 1;
  std::vector<char> blob(sizeof(usb_functionfs_strings_head) + 2 + text);
  usb_functionfs_strings_head head{};
  head.magic = htole32(FUNCTIONFS_STRINGS_MAGIC);
  head.length = htole32(static_cast<std::uint32_t>(blob.size()));
  head.str_count = htole32(1);
  head.lang_count = htole32(1);
  std::memcpy(blob.data(), &head, sizeof head);
  const std::uint16_t lang = htole16(0x0409);
  std::memcpy(blob.data() + sizeof head, &lang, 2);
  std::memcpy(blob.data() + sizeof head + 2, kInterfaceName, text);
  return blob;
}

std::string only_udc(std::string& error) {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator("/sys/class/udc", ec)) names.push_back(e.path().filename().string());
  if (names.size() == 1) return names[0];
  if (names.empty()) {
    error = "no UDC in /sys/class/udc (load dummy_hcd, or name one with --udc)";
  } else {
    error = "several UDCs in /sys/class/udc (";
    for (const auto& n : names) error += (n == names[0] ? "" : ", ") + n;
    error += "): name one with --udc";
  }
  return "";
}

}  // namespace

bool Gadget::create(const Options& o, std::string& error) {
  udc_ = o.udc.empty() ? only_udc(error) : o.udc;
  if (udc_.empty()) return false;
  if (!fs::exists(std::string(kConfigfs) + "/usb_gadget")) {
    if (::mount("none", kConfigfs, "configfs", 0, nullptr) != 0 && errno != EBUSY) {
      error = std::string("cannot mount configfs at ") + kConfigfs + ": " + std::strerror(errno);
      return false;
    }
    if (!fs::exists(std::string(kConfigfs) + "/usb_gadget")) {
      error = "no usb_gadget in configfs: load libcomposite";
      return false;
    }
  }
  path_ = std::string(kConfigfs) + "/usb_gadget/" + o.gadget;
  instance_ = "dctrig_" + o.serial;
  if (fs::exists(path_)) {
    error = path_ + " exists: another emulator (or a stale one) uses this serial";
    path_.clear();
    return false;
  }
  const std::string function = path_ + "/functions/ffs." + instance_;
  const std::string config = path_ + "/configs/c.1";
  if (!make_dir(path_, error) || !write_text(path_ + "/idVendor", hex4(o.vendor_id), error) ||
      !write_text(path_ + "/idProduct", hex4(o.product_id), error) || !write_text(path_ + "/bcdDevice", "0x0100", error) ||
      !write_text(path_ + "/bcdUSB", "0x0200", error) || !make_dir(path_ + "/strings/0x409", error) ||
      !write_text(path_ + "/strings/0x409/serialnumber", o.serial, error) ||
      !write_text(path_ + "/strings/0x409/manufacturer", "dartcatch", error) ||
      !write_text(path_ + "/strings/0x409/product", "dartcatch trigger emulator", error) || !make_dir(config, error) ||
      !write_text(config + "/MaxPower", "100", error) || !make_dir(config + "/strings/0x409", error) ||
      !write_text(config + "/strings/0x409/configuration", "trigger", error) || !make_dir(function, error))
    return false;
  if (::symlink(function.c_str(), (config + "/ffs." + instance_).c_str()) != 0 && errno != EEXIST) {
    error = "cannot link the function into the configuration: " + std::string(std::strerror(errno));
    return false;
  }
  mount_ = "/run/dartcatch-trigger-emulator/" + instance_;
  std::error_code ec;
  fs::create_directories(mount_, ec);
  if (::mount(instance_.c_str(), mount_.c_str(), "functionfs", 0, nullptr) != 0) {
    error = "cannot mount functionfs " + instance_ + " at " + mount_ + ": " + std::strerror(errno) + " (load usb_f_fs)";
    return false;
  }
  mounted_ = true;
  ep0_ = ::open((mount_ + "/ep0").c_str(), O_RDWR);
  if (ep0_ < 0) {
    error = "cannot open " + mount_ + "/ep0: " + std::strerror(errno);
    return false;
  }
  Descriptors d{};
  d.header.magic = htole32(FUNCTIONFS_DESCRIPTORS_MAGIC_V2);
  d.header.flags = htole32(FUNCTIONFS_HAS_FS_DESC | FUNCTIONFS_HAS_HS_DESC);
  d.header.length = htole32(sizeof d);
  d.fs_count = htole32(2);
  d.hs_count = htole32(2);
  d.fs = speed(64);
  d.hs = speed(512);
  if (::write(ep0_, &d, sizeof d) != static_cast<ssize_t>(sizeof d)) {
    error = "FunctionFS refused the descriptors: " + std::string(std::strerror(errno));
    return false;
  }
  const std::vector<char> strings = strings_blob();
  if (::write(ep0_, strings.data(), strings.size()) != static_cast<ssize_t>(strings.size())) {
    error = "FunctionFS refused the strings: " + std::string(std::strerror(errno));
    return false;
  }
  ep_in_ = ::open((mount_ + "/ep1").c_str(), O_RDWR);
  if (ep_in_ < 0) {
    error = "cannot open " + mount_ + "/ep1: " + std::strerror(errno);
    return false;
  }
  // Only now: a UDC bound before the descriptors are written finds no function to enumerate.
  if (!write_text(path_ + "/UDC", udc_, error)) return false;
  bound_ = true;
  return true;
}

Gadget::~Gadget() {
  std::string ignored;
  if (bound_) write_text(path_ + "/UDC", "\n", ignored);
  if (ep_in_ >= 0) ::close(ep_in_);
  if (ep0_ >= 0) ::close(ep0_);
  if (mounted_) ::umount(mount_.c_str());
  if (!mount_.empty()) ::rmdir(mount_.c_str());
  if (path_.empty()) return;
  const std::string config = path_ + "/configs/c.1";
  ::unlink((config + "/ffs." + instance_).c_str());
  ::rmdir((config + "/strings/0x409").c_str());
  ::rmdir(config.c_str());
  ::rmdir((path_ + "/functions/ffs." + instance_).c_str());
  ::rmdir((path_ + "/strings/0x409").c_str());
  ::rmdir(path_.c_str());
}

}  // namespace dartcatch::firmware_host::emulator
