#pragma once
// Why a message or a request was refused. One code per reason, so a log line (or the device's
// status reply) says exactly what was wrong. Values are on the wire (StatusReply::last_result):
// never renumber, only append.
#include <cstdint>

namespace dartcatch::firmware_host::protocol {

enum class ProtocolError : std::uint8_t {
  ok = 0,
  truncated = 1,            // fewer bytes than the header or than the header's length
  bad_length = 2,           // the header's length is not this kind's size, or bytes beyond it
  wrong_version = 3,        // header version is not kProtocolVersion
  wrong_kind = 4,           // the header names another message kind
  bad_crc = 5,              // CRC-32 trailer does not match
  unknown_request = 6,      // bRequest is not one of Request
  wrong_direction = 7,      // an IN request sent as OUT or the reverse
  bad_setup_length = 8,     // wLength is not the request's message size
  reserved_not_zero = 9,    // a reserved byte is set
  bad_period = 10,          // period < kMinPeriodNs
  bad_width = 11,           // pulse width 0 or not shorter than the period
  no_output_enabled = 12,
  bad_output_mask = 13,     // enable mask names outputs beyond kMaxOutputs
  output_timing = 14,       // an output's offset + width does not end within the period
  output_not_present = 15,  // an output enabled that this device does not have
  not_configured = 16,      // START before a valid CONFIGURE
  already_running = 17,     // CONFIGURE or START while running
  buffer_too_small = 18,    // the caller's buffer cannot hold the message
  bad_string = 19,          // firmware string not NUL-terminated within its field
  bad_state = 20,           // a status reply names a state that does not exist
};

const char* to_string(ProtocolError error);

}  // namespace dartcatch::firmware_host::protocol
