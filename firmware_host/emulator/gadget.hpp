#pragma once
// The emulator's USB device: a configfs gadget with one FunctionFS function, its descriptors
// (full and high speed: dummy_hcd runs at high speed) written to ep0, bound to a UDC. The
// destructor undoes all of it, so a test can start and stop emulators one after another.
#include <string>

#include "options.hpp"

namespace dartcatch::firmware_host::emulator {

class Gadget {
 public:
  // Builds and binds the gadget; on failure returns false with the reason in `error`.
  bool create(const Options& options, std::string& error);
  ~Gadget();

  int ep0() const { return ep0_; }
  int ep_in() const { return ep_in_; }
  const std::string& udc() const { return udc_; }
  const std::string& path() const { return path_; }

 private:
  std::string path_;      // /sys/kernel/config/usb_gadget/<name>
  std::string instance_;  // FunctionFS instance (the mount source)
  std::string mount_;     // where functionfs is mounted
  std::string udc_;
  bool mounted_ = false;
  bool bound_ = false;
  int ep0_ = -1;
  int ep_in_ = -1;
};

}  // namespace dartcatch::firmware_host::emulator
