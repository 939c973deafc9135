#pragma once
// The USB trigger controller protocol (docs/trigger-usb-protocol.md): the numbers both sides
// agree on. Portable: standard headers only, so the controller's firmware compiles the same
// files as the host driver and the gadget emulator.
#include <cstddef>
#include <cstdint>

namespace dartcatch::firmware_host::protocol {

// Bumped on any change of a layout or a meaning; the host refuses a device of another version.
inline constexpr std::uint8_t kProtocolVersion = 1;

// pid.codes' test VID:PID; a production board gets its own PID.
inline constexpr std::uint16_t kDefaultVendorId = 0x1209;
inline constexpr std::uint16_t kDefaultProductId = 0x0001;

// The vendor-specific interface that carries the protocol (one bulk IN endpoint for events).
inline constexpr std::uint8_t kInterfaceClass = 0xFF;
inline constexpr std::uint8_t kInterfaceSubClass = 0xDC;
inline constexpr std::uint8_t kInterfaceProtocol = 0x01;

// bmRequestType of the vendor requests: vendor type, interface recipient (wIndex = the
// interface number), direction by request.
inline constexpr std::uint8_t kRequestTypeOut = 0x41;  // host -> device, vendor, interface
inline constexpr std::uint8_t kRequestTypeIn = 0xC1;   // device -> host, vendor, interface

// bRequest codes; the same byte is the `kind` in the payload header of that request's message.
enum class Request : std::uint8_t {
  get_version = 0x01,  // IN:  VersionReply (its layout never changes, so any version can be named)
  configure = 0x02,    // OUT: Configure
  start = 0x03,        // OUT: Start (session id)
  stop = 0x04,         // OUT: Stop
  ping = 0x05,         // IN:  PingReply; wValue = the host's ping id; stamped on receipt of the SETUP
  get_status = 0x06,   // IN:  StatusReply, incl. the result of the last OUT request
};
// Kind byte of the records streamed on the bulk IN endpoint.
inline constexpr std::uint8_t kEventKind = 0x80;

// Capability bits in VersionReply::capabilities.
inline constexpr std::uint32_t kCapPing = 1u << 0;             // PING answered with a device timestamp
inline constexpr std::uint32_t kCapOverflowReport = 1u << 1;   // events carry the device's drop count
inline constexpr std::uint32_t kCapPerOutputWidth = 1u << 2;   // outputs may have their own width
inline constexpr std::uint32_t kCapPulseCount = 1u << 3;       // Configure::count honoured

inline constexpr std::size_t kMaxOutputs = 4;          // = trigger::kMaxTriggerOutputs
inline constexpr std::size_t kFirmwareStringSize = 32; // NUL-padded
inline constexpr std::int64_t kMinPeriodNs = 1000;     // 1 MHz, as trigger::validate()

// Every message: header (version, kind, length of the whole message) + body + CRC-32 trailer.
inline constexpr std::size_t kHeaderSize = 4;
inline constexpr std::size_t kCrcSize = 4;

// Whole message sizes (header and CRC included).
inline constexpr std::size_t kVersionReplySize = kHeaderSize + 44 + kCrcSize;  // 52
inline constexpr std::size_t kConfigureSize = kHeaderSize + 56 + kCrcSize;     // 64
inline constexpr std::size_t kStartSize = kHeaderSize + 4 + kCrcSize;          // 12
inline constexpr std::size_t kStopSize = kHeaderSize + 4 + kCrcSize;           // 12
inline constexpr std::size_t kPingReplySize = kHeaderSize + 12 + kCrcSize;     // 20
inline constexpr std::size_t kStatusReplySize = kHeaderSize + 36 + kCrcSize;   // 44
inline constexpr std::size_t kEventRecordSize = 32;  // divides every bulk max packet (64, 512)
inline constexpr std::size_t kMaxMessageSize = 64;

// Event record flags.
inline constexpr std::uint16_t kEventOverflow = 1u << 0;  // the device dropped `dropped_before` records before this one
inline constexpr std::uint16_t kEventLate = 1u << 1;      // the pulse was made later than scheduled
inline constexpr std::uint16_t kEventLast = 1u << 2;      // the configured count is reached; the device stopped

}  // namespace dartcatch::firmware_host::protocol
