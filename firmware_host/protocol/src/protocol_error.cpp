#include "dartcatch/firmware_host/protocol/protocol_error.hpp"

namespace dartcatch::firmware_host::protocol {

const char* to_string(ProtocolError error) {
  switch (error) {
    case ProtocolError::ok: return "ok";
    case ProtocolError::truncated: return "truncated message";
    case ProtocolError::bad_length: return "length field does not match the message kind";
    case ProtocolError::wrong_version: return "wrong protocol version";
    case ProtocolError::wrong_kind: return "wrong message kind";
    case ProtocolError::bad_crc: return "CRC mismatch";
    case ProtocolError::unknown_request: return "unknown request";
    case ProtocolError::wrong_direction: return "request sent in the wrong direction";
    case ProtocolError::bad_setup_length: return "wLength does not match the request";
    case ProtocolError::reserved_not_zero: return "reserved field not zero";
    case ProtocolError::bad_period: return "period below 1000 ns";
    case ProtocolError::bad_width: return "pulse width 0 or not shorter than the period";
    case ProtocolError::no_output_enabled: return "no output enabled";
    case ProtocolError::bad_output_mask: return "enable mask names outputs beyond 4";
    case ProtocolError::output_timing: return "output offset + width does not end within the period";
    case ProtocolError::output_not_present: return "output not present on this device";
    case ProtocolError::not_configured: return "start before a valid configure";
    case ProtocolError::already_running: return "device is running";
    case ProtocolError::buffer_too_small: return "buffer too small";
    case ProtocolError::bad_string: return "string not NUL-terminated";
    case ProtocolError::bad_state: return "unknown device state";
  }
  return "unknown protocol error";
}

}  // namespace dartcatch::firmware_host::protocol
