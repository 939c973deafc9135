#include "usb_link.hpp"

#include <time.h>

#include <array>

namespace dartcatch::firmware_host::detail {
namespace {

namespace proto = protocol;
constexpr unsigned kControlTimeoutMs = 3000;  // generous: the emulated VM is slow

std::string hex4(unsigned v) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "%04x", v);
  return buf;
}

std::string usb_error(int rc) { return std::string(libusb_error_name(rc)); }

std::string read_string(libusb_device_handle* h, std::uint8_t index) {
  if (index == 0) return "";
  unsigned char buf[256];
  const int n = libusb_get_string_descriptor_ascii(h, index, buf, sizeof buf);
  return n > 0 ? std::string(reinterpret_cast<char*>(buf), static_cast<std::size_t>(n)) : "";
}

std::string bus_port_of(libusb_device* d) {
  std::uint8_t ports[8];
  const int n = libusb_get_port_numbers(d, ports, sizeof ports);
  std::string s = std::to_string(libusb_get_bus_number(d));
  for (int i = 0; i < n; ++i) s += (i == 0 ? "-" : ".") + std::to_string(ports[i]);
  return s;
}

// The protocol's interface and its bulk (or interrupt) IN endpoint, from the active configuration.
bool find_interface(libusb_device* d, int& interface, std::uint8_t& endpoint, std::uint16_t& max_packet) {
  libusb_config_descriptor* config = nullptr;
  if (libusb_get_active_config_descriptor(d, &config) != 0) return false;
  bool found = false;
  for (int i = 0; i < config->bNumInterfaces && !found; ++i) {
    for (int a = 0; a < config->interface[i].num_altsetting && !found; ++a) {
      const libusb_interface_descriptor& alt = config->interface[i].altsetting[a];
      if (alt.bInterfaceClass != proto::kInterfaceClass || alt.bInterfaceSubClass != proto::kInterfaceSubClass ||
          alt.bInterfaceProtocol != proto::kInterfaceProtocol)
        continue;
      for (int e = 0; e < alt.bNumEndpoints; ++e) {
        const libusb_endpoint_descriptor& ep = alt.endpoint[e];
        const int type = ep.bmAttributes & LIBUSB_TRANSFER_TYPE_MASK;
        if ((ep.bEndpointAddress & LIBUSB_ENDPOINT_IN) &&
            (type == LIBUSB_TRANSFER_TYPE_BULK || type == LIBUSB_TRANSFER_TYPE_INTERRUPT)) {
          interface = alt.bInterfaceNumber;
          endpoint = ep.bEndpointAddress;
          max_packet = static_cast<std::uint16_t>(ep.wMaxPacketSize & 0x7FF);
          found = true;
          break;
        }
      }
    }
  }
  libusb_free_config_descriptor(config);
  return found;
}

Result<std::vector<std::uint8_t>> control_in(libusb_device_handle* h, int interface, proto::Request r, std::uint16_t value,
                                             std::size_t size) {
  std::vector<std::uint8_t> buf(size);
  const int n = libusb_control_transfer(h, proto::kRequestTypeIn, static_cast<std::uint8_t>(r), value,
                                        static_cast<std::uint16_t>(interface), buf.data(), static_cast<std::uint16_t>(size),
                                        kControlTimeoutMs);
  if (n < 0) return fail(usb_error(n));
  buf.resize(static_cast<std::size_t>(n));
  return buf;
}

}  // namespace

std::int64_t monotonic_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

std::string describe(const UsbMatch& m) {
  std::string s = hex4(m.vendor_id) + ":" + hex4(m.product_id);
  if (!m.serial.empty()) s += " serial " + m.serial;
  return s;
}

Result<std::shared_ptr<UsbContext>> UsbContext::create() {
  auto c = std::shared_ptr<UsbContext>(new UsbContext());
  const int rc = libusb_init(&c->ctx_);
  if (rc != 0) return fail("usb trigger: libusb_init failed: " + usb_error(rc));
  return c;
}

UsbContext::~UsbContext() {
  if (list_ != nullptr) libusb_free_device_list(list_, 1);
  if (ctx_ != nullptr) libusb_exit(ctx_);
}

std::vector<UsbSeen> UsbContext::scan(const UsbMatch& match) {
  std::vector<UsbSeen> out;
  if (list_ != nullptr) libusb_free_device_list(list_, 1);
  list_ = nullptr;
  const ssize_t n = libusb_get_device_list(ctx_, &list_);
  for (ssize_t i = 0; i < n; ++i) {
    libusb_device_descriptor d{};
    if (libusb_get_device_descriptor(list_[i], &d) != 0) continue;
    if (d.idVendor != match.vendor_id || d.idProduct != match.product_id) continue;
    UsbSeen seen;
    seen.device = list_[i];
    seen.bus_port = bus_port_of(list_[i]);
    libusb_device_handle* h = nullptr;
    const int rc = libusb_open(list_[i], &h);
    if (rc != 0) {
      seen.open_error = "cannot open: " + usb_error(rc);
    } else {
      seen.serial = read_string(h, d.iSerialNumber);
      seen.product = read_string(h, d.iProduct);
      libusb_close(h);
    }
    if (!match.serial.empty() && seen.serial != match.serial) continue;
    out.push_back(seen);
  }
  return out;
}

Result<proto::VersionReply> read_version(libusb_device_handle* h, int interface) {
  auto bytes = control_in(h, interface, proto::Request::get_version, 0, proto::kVersionReplySize);
  if (!bytes) return fail("version request failed: " + bytes.error().message);
  proto::VersionReply v;
  if (const auto e = proto::decode(proto::In(*bytes), v); e != proto::ProtocolError::ok)
    return fail(std::string("malformed version reply: ") + proto::to_string(e));
  return v;
}

Result<std::unique_ptr<UsbLink>> UsbLink::open(std::shared_ptr<UsbContext> context, const UsbSeen& seen) {
  std::unique_ptr<UsbLink> link(new UsbLink());
  link->context_ = std::move(context);
  libusb_device_descriptor d{};
  libusb_get_device_descriptor(seen.device, &d);
  link->where_ = hex4(d.idVendor) + ":" + hex4(d.idProduct) + " serial " + seen.serial + " at " + seen.bus_port;
  const std::string what = "usb trigger " + link->where_ + ": ";
  if (!seen.open_error.empty()) return fail(what + seen.open_error);
  if (!find_interface(seen.device, link->interface_, link->endpoint_in_, link->max_packet_))
    return fail(what + "no vendor interface ff/dc/01 with an IN endpoint: not a dartcatch trigger controller");
  if (link->max_packet_ < proto::kEventRecordSize || link->max_packet_ % proto::kEventRecordSize != 0)
    return fail(what + "IN endpoint max packet " + std::to_string(link->max_packet_) + " is not a multiple of the " +
                std::to_string(proto::kEventRecordSize) + "-byte event record");
  int rc = libusb_open(seen.device, &link->handle_);
  if (rc != 0) return fail(what + "cannot open: " + usb_error(rc));
  libusb_set_auto_detach_kernel_driver(link->handle_, 1);
  rc = libusb_claim_interface(link->handle_, link->interface_);
  if (rc != 0) {
    libusb_close(link->handle_);
    link->handle_ = nullptr;
    return fail(what + "cannot claim interface " + std::to_string(link->interface_) + ": " + usb_error(rc) +
                (rc == LIBUSB_ERROR_BUSY ? " (another program has it)" : ""));
  }
  auto version = read_version(link->handle_, link->interface_);
  if (!version) return fail(what + version.error().message);
  link->version_ = *version;
  if (version->protocol_version != proto::kProtocolVersion)
    return fail(what + "the device speaks trigger protocol version " + std::to_string(version->protocol_version) +
                " (firmware '" + version->firmware.data() + "'), this host speaks version " +
                std::to_string(proto::kProtocolVersion) +
                ": update the firmware or the host (docs/trigger-usb-protocol.md)");
  return link;
}

UsbLink::~UsbLink() {
  if (handle_ == nullptr) return;
  libusb_release_interface(handle_, interface_);
  libusb_close(handle_);
}

Result<proto::StatusReply> UsbLink::status() {
  auto bytes = control_in(handle_, interface_, proto::Request::get_status, 0, proto::kStatusReplySize);
  if (!bytes) return fail("status request failed: " + bytes.error().message);
  proto::StatusReply s;
  if (const auto e = proto::decode(proto::In(*bytes), s); e != proto::ProtocolError::ok)
    return fail(std::string("malformed status reply: ") + proto::to_string(e));
  return s;
}

Result<void> UsbLink::command(proto::Request request, proto::In message) {
  const auto before = status();
  if (!before) return fail(before.error().message);
  const int n = libusb_control_transfer(handle_, proto::kRequestTypeOut, static_cast<std::uint8_t>(request), 0,
                                        static_cast<std::uint16_t>(interface_), const_cast<std::uint8_t*>(message.data()),
                                        static_cast<std::uint16_t>(message.size()), kControlTimeoutMs);
  if (n < 0 && n != LIBUSB_ERROR_PIPE) return fail("request " + std::to_string(static_cast<int>(request)) + " failed: " + usb_error(n));
  const auto after = status();
  if (!after) return fail(after.error().message);
  if (after->command_count == before->command_count || after->last_request != static_cast<std::uint8_t>(request))
    return fail("request " + std::to_string(static_cast<int>(request)) + " was not seen by the device");
  if (after->last_result != proto::ProtocolError::ok)
    return fail(std::string("the device refused request ") + std::to_string(static_cast<int>(request)) + ": " +
                proto::to_string(after->last_result));
  return {};
}

Result<PingExchange> UsbLink::ping(std::uint16_t id) {
  std::array<std::uint8_t, proto::kPingReplySize> buf{};
  PingExchange x;
  x.host_send_ns = monotonic_ns();
  const int n = libusb_control_transfer(handle_, proto::kRequestTypeIn, static_cast<std::uint8_t>(proto::Request::ping), id,
                                        static_cast<std::uint16_t>(interface_), buf.data(), static_cast<std::uint16_t>(buf.size()),
                                        kControlTimeoutMs);
  x.host_recv_ns = monotonic_ns();
  if (n < 0) return fail("ping failed: " + usb_error(n));
  proto::PingReply reply;
  if (const auto e = proto::decode(proto::In(buf.data(), static_cast<std::size_t>(n)), reply); e != proto::ProtocolError::ok)
    return fail(std::string("malformed ping reply: ") + proto::to_string(e));
  if (reply.ping_id != id) return fail("ping reply " + std::to_string(reply.ping_id) + " for ping " + std::to_string(id));
  x.device_ns = reply.device_ns;
  return x;
}

}  // namespace dartcatch::firmware_host::detail
