#pragma once
// A Linux SocketCAN raw socket bound to one interface: non-blocking sends, receive filters for
// the wanted identifiers, error frames, software (and, where the adapter has them, hardware)
// transmit timestamps through the socket's error queue, CAN FD when asked for.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "dartcatch/drivers/can/can_port.hpp"
#include "dartcatch/drivers/error.hpp"

namespace dartcatch::can {

struct SocketCanOptions {
  std::string interface;                  // "can0", "vcan0"
  std::vector<std::uint32_t> receive_ids; // exact 11-bit identifiers to receive; empty: none
  bool fd = false;                        // allow CAN FD frames (CAN_RAW_FD_FRAMES)
  bool error_frames = true;               // receive controller error frames
  bool timestamps = true;                 // software RX stamps, software + hardware TX stamps
  int send_buffer_bytes = 0;              // SO_SNDBUF; 0: the kernel's default
  int receive_buffer_bytes = 0;           // SO_RCVBUF; 0: the kernel's default
};

class SocketCanPort final : public CanPort {
 public:
  // Fails with a message naming the interface: missing, down, not a CAN device, no CAN FD.
  static Result<std::unique_ptr<SocketCanPort>> open(const SocketCanOptions& options);
  ~SocketCanPort() override;
  SocketCanPort(const SocketCanPort&) = delete;
  SocketCanPort& operator=(const SocketCanPort&) = delete;

  SendResult send(const CanFrame& frame) noexcept override;
  std::optional<Received> receive(ReceiveStatus* why = nullptr) noexcept override;
  std::optional<TxStamp> tx_stamp() noexcept override;
  void wait(std::int64_t timeout_ns) noexcept override;

  int native_handle() const noexcept { return fd_; }

 private:
  SocketCanPort(int fd, bool fd_frames) : fd_(fd), fd_frames_(fd_frames) {}
  int fd_ = -1;
  bool fd_frames_ = false;
};

// CLOCK_MONOTONIC now, ns.
std::int64_t monotonic_now_ns() noexcept;

}  // namespace dartcatch::can
