// SocketCanPort: a raw CAN socket. Kernel software timestamps are CLOCK_REALTIME; they are
// converted to CLOCK_MONOTONIC (the appliance's clock) with the offset between the two clocks
// read at conversion time (a few hundred ns of error, far below what is measured with them).
#include "dartcatch/drivers/can/socketcan.hpp"

#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <linux/errqueue.h>
#include <linux/net_tstamp.h>
#include <net/if.h>
#include <net/if_arp.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <ctime>

namespace dartcatch::can {

namespace {

std::int64_t clock_ns(clockid_t clock) noexcept {
  timespec ts{};
  clock_gettime(clock, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

std::int64_t realtime_to_monotonic(const timespec& ts) noexcept {
  if (ts.tv_sec == 0 && ts.tv_nsec == 0) return 0;
  const std::int64_t offset = clock_ns(CLOCK_REALTIME) - clock_ns(CLOCK_MONOTONIC);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec - offset;
}

std::string errno_text(int e) { return std::string(std::strerror(e)) + " (errno " + std::to_string(e) + ")"; }

void from_kernel(const canfd_frame& k, bool fd, CanFrame& out) noexcept {
  out.id = k.can_id & CAN_SFF_MASK;
  out.fd = fd;
  out.len = k.len > (fd ? CANFD_MAX_DLEN : CAN_MAX_DLEN) ? static_cast<std::uint8_t>(fd ? CANFD_MAX_DLEN : CAN_MAX_DLEN)
                                                         : k.len;
  std::memcpy(out.data.data(), k.data, out.len);
}

BusEvent bus_event(const canfd_frame& k) noexcept {
  BusEvent e;
  e.error_class = k.can_id & CAN_ERR_MASK;
  e.bus_off = (e.error_class & CAN_ERR_BUSOFF) != 0;
  e.restarted = (e.error_class & CAN_ERR_RESTARTED) != 0;
  if ((e.error_class & CAN_ERR_CRTL) != 0) {
    const std::uint8_t c = k.data[1];
    e.error_passive = (c & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE | CAN_ERR_CRTL_RX_WARNING |
                            CAN_ERR_CRTL_TX_WARNING)) != 0;
    e.error_active = (c & CAN_ERR_CRTL_ACTIVE) != 0;
  }
  e.other = (e.error_class & ~static_cast<std::uint32_t>(CAN_ERR_BUSOFF | CAN_ERR_RESTARTED | CAN_ERR_CRTL)) != 0;
  return e;
}

// The software and hardware stamps of an SCM_TIMESTAMPING control message, if there is one.
void read_stamps(msghdr& msg, std::int64_t& software_ns, std::int64_t& hardware_ns,
                 std::uint32_t* dropped = nullptr) noexcept {
  software_ns = 0;
  hardware_ns = 0;
  for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
    if (dropped != nullptr && c->cmsg_level == SOL_SOCKET && c->cmsg_type == SO_RXQ_OVFL) {
      std::memcpy(dropped, CMSG_DATA(c), sizeof *dropped);
    }
    if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SCM_TIMESTAMPING) {
      timespec ts[3];
      std::memcpy(ts, CMSG_DATA(c), sizeof ts);
      software_ns = realtime_to_monotonic(ts[0]);
      hardware_ns = static_cast<std::int64_t>(ts[2].tv_sec) * 1'000'000'000 + ts[2].tv_nsec;
    }
  }
}

}  // namespace

std::int64_t monotonic_now_ns() noexcept { return clock_ns(CLOCK_MONOTONIC); }

Result<std::unique_ptr<SocketCanPort>> SocketCanPort::open(const SocketCanOptions& o) {
  const std::string where = "CAN interface '" + o.interface + "'";
  if (o.interface.empty() || o.interface.size() >= IFNAMSIZ) return fail(where + ": not a valid interface name");
  const int s = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (s < 0) {
    const int e = errno;
    if (e == EAFNOSUPPORT || e == EPROTONOSUPPORT) {
      return fail(where + ": this kernel has no SocketCAN raw sockets (modules can, can-raw): " + errno_text(e));
    }
    return fail(where + ": cannot create a CAN socket: " + errno_text(e));
  }
  auto close_with = [s](std::string message) {
    ::close(s);
    return fail(std::move(message));
  };
  ifreq ifr{};
  std::memcpy(ifr.ifr_name, o.interface.c_str(), o.interface.size() + 1);
  if (::ioctl(s, SIOCGIFINDEX, &ifr) < 0) {
    return close_with(where + " does not exist (" + errno_text(errno) + "); is the adapter plugged in / " +
                      "the interface created?");
  }
  const int ifindex = ifr.ifr_ifindex;
  if (::ioctl(s, SIOCGIFHWADDR, &ifr) == 0 && ifr.ifr_hwaddr.sa_family != ARPHRD_CAN) {
    return close_with(where + " is not a CAN interface");
  }
  if (::ioctl(s, SIOCGIFFLAGS, &ifr) < 0) return close_with(where + ": cannot read its flags: " + errno_text(errno));
  if ((ifr.ifr_flags & IFF_UP) == 0) {
    return close_with(where + " is down (ip link set " + o.interface + " up)");
  }
  if (o.fd) {
    if (::ioctl(s, SIOCGIFMTU, &ifr) < 0 || ifr.ifr_mtu != static_cast<int>(CANFD_MTU)) {
      return close_with(where + " does not carry CAN FD frames (MTU is not " + std::to_string(CANFD_MTU) + ")");
    }
    const int on = 1;
    if (::setsockopt(s, SOL_CAN_RAW, CAN_RAW_FD_FRAMES, &on, sizeof on) < 0) {
      return close_with(where + ": CAN FD frames refused: " + errno_text(errno));
    }
  }
  std::vector<can_filter> filters;
  for (const std::uint32_t id : o.receive_ids) {
    filters.push_back(can_filter{id & CAN_SFF_MASK, CAN_SFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG});
  }
  if (::setsockopt(s, SOL_CAN_RAW, CAN_RAW_FILTER, filters.empty() ? nullptr : filters.data(),
                   static_cast<socklen_t>(filters.size() * sizeof(can_filter))) < 0) {
    return close_with(where + ": receive filters refused: " + errno_text(errno));
  }
  if (o.error_frames) {
    const can_err_mask_t mask = CAN_ERR_MASK;
    if (::setsockopt(s, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &mask, sizeof mask) < 0) {
      return close_with(where + ": error-frame filter refused: " + errno_text(errno));
    }
  }
  if (o.timestamps) {
    const int flags = SOF_TIMESTAMPING_SOFTWARE | SOF_TIMESTAMPING_TX_SOFTWARE | SOF_TIMESTAMPING_RX_SOFTWARE |
                      SOF_TIMESTAMPING_RAW_HARDWARE | SOF_TIMESTAMPING_TX_HARDWARE | SOF_TIMESTAMPING_RX_HARDWARE;
    if (::setsockopt(s, SOL_SOCKET, SO_TIMESTAMPING, &flags, sizeof flags) < 0) {
      return close_with(where + ": SO_TIMESTAMPING refused: " + errno_text(errno));
    }
  }
  // The kernel says with every frame how many it dropped for this socket: a full receive
  // queue is then counted, not silent.
  if (const int on = 1; ::setsockopt(s, SOL_SOCKET, SO_RXQ_OVFL, &on, sizeof on) < 0) {
    return close_with(where + ": SO_RXQ_OVFL refused: " + errno_text(errno));
  }
  if (o.receive_buffer_bytes > 0 &&
      ::setsockopt(s, SOL_SOCKET, SO_RCVBUF, &o.receive_buffer_bytes, sizeof o.receive_buffer_bytes) < 0) {
    return close_with(where + ": SO_RCVBUF refused: " + errno_text(errno));
  }
  if (o.send_buffer_bytes > 0 &&
      ::setsockopt(s, SOL_SOCKET, SO_SNDBUF, &o.send_buffer_bytes, sizeof o.send_buffer_bytes) < 0) {
    return close_with(where + ": SO_SNDBUF refused: " + errno_text(errno));
  }
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = ifindex;
  if (::bind(s, reinterpret_cast<sockaddr*>(&addr), sizeof addr) < 0) {
    return close_with(where + ": bind failed: " + errno_text(errno));
  }
  return std::unique_ptr<SocketCanPort>(new SocketCanPort(s, o.fd));
}

SocketCanPort::~SocketCanPort() {
  if (fd_ >= 0) ::close(fd_);
}

SendResult SocketCanPort::send(const CanFrame& frame) noexcept {
  canfd_frame k{};
  k.can_id = frame.id & CAN_SFF_MASK;
  const bool fd = frame.fd && fd_frames_;
  k.len = frame.len > (fd ? CANFD_MAX_DLEN : CAN_MAX_DLEN) ? static_cast<std::uint8_t>(fd ? CANFD_MAX_DLEN : CAN_MAX_DLEN)
                                                           : frame.len;
  std::memcpy(k.data, frame.data.data(), k.len);
  const std::size_t size = fd ? CANFD_MTU : CAN_MTU;
  const ssize_t n = ::send(fd_, &k, size, MSG_DONTWAIT);
  if (n == static_cast<ssize_t>(size)) return {SendStatus::sent, 0};
  const int e = n < 0 ? errno : EIO;
  switch (e) {
    case ENOBUFS:
    case EAGAIN:
      return {SendStatus::queue_full, e};
    case ENETDOWN:
      return {SendStatus::link_down, e};
    case ENODEV:
    case ENXIO:
      return {SendStatus::no_device, e};
    default:
      return {SendStatus::error, e};
  }
}

std::optional<Received> SocketCanPort::receive(ReceiveStatus* why) noexcept {
  if (why != nullptr) *why = ReceiveStatus::empty;
  canfd_frame k{};
  iovec iov{&k, sizeof k};
  alignas(cmsghdr) char control[256];
  msghdr msg{};
  msg.msg_iov = &iov;
  msg.msg_iovlen = 1;
  msg.msg_control = control;
  msg.msg_controllen = sizeof control;
  const ssize_t n = ::recvmsg(fd_, &msg, MSG_DONTWAIT);
  if (n < 0) {
    if (why != nullptr && (errno == ENETDOWN)) *why = ReceiveStatus::link_event;
    if (why != nullptr && (errno == ENODEV || errno == ENXIO)) *why = ReceiveStatus::no_device;
    return std::nullopt;
  }
  if (n != static_cast<ssize_t>(CAN_MTU) && n != static_cast<ssize_t>(CANFD_MTU)) return std::nullopt;
  Received r;
  std::int64_t hardware = 0;
  read_stamps(msg, r.rx_ns, hardware, &r.dropped_before);
  if (r.rx_ns == 0) r.rx_ns = monotonic_now_ns();
  if ((k.can_id & CAN_ERR_FLAG) != 0) {
    r.is_error = true;
    r.event = bus_event(k);
    return r;
  }
  from_kernel(k, n == static_cast<ssize_t>(CANFD_MTU), r.frame);
  return r;
}

std::optional<TxStamp> SocketCanPort::tx_stamp() noexcept {
  canfd_frame k{};
  iovec iov{&k, sizeof k};
  alignas(cmsghdr) char control[512];
  msghdr msg{};
  msg.msg_iov = &iov;
  msg.msg_iovlen = 1;
  msg.msg_control = control;
  msg.msg_controllen = sizeof control;
  const ssize_t n = ::recvmsg(fd_, &msg, MSG_ERRQUEUE | MSG_DONTWAIT);
  if (n < 0) return std::nullopt;
  TxStamp t;
  read_stamps(msg, t.software_ns, t.hardware_ns);
  from_kernel(k, n == static_cast<ssize_t>(CANFD_MTU), t.frame);
  return t;
}

void SocketCanPort::wait(std::int64_t timeout_ns) noexcept {
  pollfd p{fd_, POLLIN, 0};
  const int ms = timeout_ns <= 0 ? 0 : static_cast<int>((timeout_ns + 999'999) / 1'000'000);
  ::poll(&p, 1, ms);
  if ((p.revents & POLLERR) != 0) {
    // A pending socket error (the link went down) keeps POLLERR raised until it is read; the
    // send path sees the link state anyway, so reading it here is enough.
    int error = 0;
    socklen_t len = sizeof error;
    ::getsockopt(fd_, SOL_SOCKET, SO_ERROR, &error, &len);
  }
}

}  // namespace dartcatch::can
