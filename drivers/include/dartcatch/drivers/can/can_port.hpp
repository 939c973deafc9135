#pragma once
// What the CAN sink and the robot simulator need of a CAN channel. SocketCanPort
// (socketcan.hpp) is the real one; tests use scripted ports. Every call is non-blocking except
// wait(), and none allocates or throws.
#include <cstdint>
#include <optional>

#include "dartcatch/drivers/can/can_frame.hpp"

namespace dartcatch::can {

enum class SendStatus {
  sent,        // handed to the interface's queue
  queue_full,  // ENOBUFS/EAGAIN: the interface's queue is full; try again later
  link_down,   // ENETDOWN: the interface exists but is down
  no_device,   // ENODEV/ENXIO: the interface is gone; the channel must be opened again
  error,       // anything else (errno in SendResult)
};

struct SendResult {
  SendStatus status = SendStatus::sent;
  int error_number = 0;
};

// Controller error frames (CAN_ERR_FLAG), reduced to what the appliance acts on.
struct BusEvent {
  bool bus_off = false;
  bool restarted = false;      // the controller left bus-off
  bool error_passive = false;  // error-passive or warning level reached
  bool error_active = false;   // back to error-active
  bool other = false;          // lost arbitration, protocol violation, ACK missing, ...
  std::uint32_t error_class = 0;  // the raw CAN_ERR_* class bits
};

struct Received {
  CanFrame frame;
  std::int64_t rx_ns = 0;  // CLOCK_MONOTONIC, from the kernel's software receive stamp
  bool is_error = false;   // an error frame: see `event`, `frame` is meaningless
  BusEvent event;
  // Frames the kernel dropped for this socket since it opened (its receive queue was full),
  // as of this frame (SO_RXQ_OVFL); 0 where the port cannot tell.
  std::uint32_t dropped_before = 0;
};

// The kernel's record that a frame left: a software stamp (when the driver handed it on),
// converted to CLOCK_MONOTONIC, and, where the adapter has it, a hardware stamp in the
// adapter's own clock (raw, as the kernel gives it).
struct TxStamp {
  CanFrame frame;
  std::int64_t software_ns = 0;  // 0: none
  std::int64_t hardware_ns = 0;  // 0: none
};

// Why receive() returned nothing.
enum class ReceiveStatus { empty, link_event, no_device };

class CanPort {
 public:
  virtual ~CanPort() = default;
  virtual SendResult send(const CanFrame& frame) noexcept = 0;
  // The next received frame or error frame; nullopt when nothing is waiting (`why` says more).
  virtual std::optional<Received> receive(ReceiveStatus* why = nullptr) noexcept = 0;
  // The next transmit timestamp, if any is waiting.
  virtual std::optional<TxStamp> tx_stamp() noexcept = 0;
  // Waits until a frame, a stamp or an error is there to read, or `timeout_ns` has passed.
  virtual void wait(std::int64_t timeout_ns) noexcept = 0;
};

}  // namespace dartcatch::can
