#pragma once
// One connection to a USB trigger controller: its own libusb context (fresh per connection:
// without udevd, libusb's device list never learns of a replugged device), the device handle with
// the protocol's interface claimed, the bulk IN endpoint as the descriptors say (the UDC may
// renumber it), and the protocol's control requests. Set-up code: errors are values with text.
#include <libusb.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "dartcatch/drivers/error.hpp"
#include "dartcatch/firmware_host/clock_sync.hpp"
#include "dartcatch/firmware_host/protocol/messages.hpp"

namespace dartcatch::firmware_host::detail {

struct UsbMatch {
  std::uint16_t vendor_id = 0;
  std::uint16_t product_id = 0;
  std::string serial;  // "": any
};

// A matching device seen on the bus (before it is claimed).
struct UsbSeen {
  libusb_device* device = nullptr;  // referenced while the enclosing list lives
  std::string serial, product, bus_port;
  std::string open_error;  // why it could not be opened to read its strings ("" when it could)
};

class UsbContext {
 public:
  static Result<std::shared_ptr<UsbContext>> create();
  ~UsbContext();
  libusb_context* get() const { return ctx_; }
  // Every device with the VID:PID (and serial, when given), with its strings.
  std::vector<UsbSeen> scan(const UsbMatch& match);

 private:
  libusb_context* ctx_ = nullptr;
  libusb_device** list_ = nullptr;
};

std::string describe(const UsbMatch& match);  // "1209:0001 serial DC0001" / "1209:0001"

class UsbLink {
 public:
  // Opens `seen`, claims the trigger interface, reads the endpoint and the version.
  static Result<std::unique_ptr<UsbLink>> open(std::shared_ptr<UsbContext> context, const UsbSeen& seen);
  ~UsbLink();

  libusb_context* context() const { return context_->get(); }
  libusb_device_handle* handle() const { return handle_; }
  std::uint8_t endpoint_in() const { return endpoint_in_; }
  std::uint16_t max_packet() const { return max_packet_; }
  const protocol::VersionReply& version() const { return version_; }
  const std::string& where() const { return where_; }  // "1209:0001 serial DC0001 at 1-1"

  Result<protocol::StatusReply> status();
  // An OUT request, then its outcome from the status reply.
  Result<void> command(protocol::Request request, protocol::In message);
  // One exchange: host clock before, device stamp, host clock after.
  Result<PingExchange> ping(std::uint16_t id);

 private:
  UsbLink() = default;
  std::shared_ptr<UsbContext> context_;
  libusb_device_handle* handle_ = nullptr;
  int interface_ = -1;
  std::uint8_t endpoint_in_ = 0;
  std::uint16_t max_packet_ = 0;
  protocol::VersionReply version_{};
  std::string where_;
};

// The version request alone, for listing (the layout of its reply never changes).
Result<protocol::VersionReply> read_version(libusb_device_handle* handle, int interface);

std::int64_t monotonic_ns();

}  // namespace dartcatch::firmware_host::detail
