#include "dartcatch/drivers/aravis/private_network.hpp"

#include <arpa/inet.h>
#include <net/if.h>
#include <netinet/in.h>
#include <sched.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>

namespace dartcatch::aravis {

namespace {

std::string os_error(const std::string& what) { return what + ": " + std::strerror(errno); }

// Unprivileged: a user namespace first (we are root inside it), mapping our own ids.
bool enter_user_namespace() {
  const uid_t uid = getuid();
  const gid_t gid = getgid();
  if (unshare(CLONE_NEWUSER | CLONE_NEWNET) != 0) return false;
  std::ofstream("/proc/self/setgroups") << "deny";
  std::ofstream("/proc/self/uid_map") << "0 " << uid << " 1";
  std::ofstream("/proc/self/gid_map") << "0 " << gid << " 1";
  return true;
}

}  // namespace

Result<void> enter_private_network(const std::vector<std::string>& extra_loopback_addresses) {
  if (unshare(CLONE_NEWNET) != 0 && !enter_user_namespace()) {
    return fail(os_error("private network namespace (unshare CLONE_NEWNET; needs root or user namespaces)"));
  }
  const int fd = socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return fail(os_error("private network namespace: socket"));
  ifreq ifr{};
  std::strncpy(ifr.ifr_name, "lo", IFNAMSIZ - 1);
  if (ioctl(fd, SIOCGIFFLAGS, &ifr) != 0 || (ifr.ifr_flags |= IFF_UP | IFF_RUNNING, ioctl(fd, SIOCSIFFLAGS, &ifr) != 0)) {
    const std::string e = os_error("private network namespace: bringing lo up");
    close(fd);
    return fail(e);
  }
  int label = 1;
  for (const std::string& address : extra_loopback_addresses) {
    ifreq alias{};
    const std::string name = "lo:" + std::to_string(label++);
    // The zeroed ifreq keeps the name terminated; a name that does not fit is refused.
    if (name.size() >= IFNAMSIZ) {
      close(fd);
      return fail("private network namespace: too many loopback addresses");
    }
    std::memcpy(alias.ifr_name, name.data(), name.size());
    auto* in = reinterpret_cast<sockaddr_in*>(&alias.ifr_addr);
    in->sin_family = AF_INET;
    if (inet_pton(AF_INET, address.c_str(), &in->sin_addr) != 1) {
      close(fd);
      return fail("private network namespace: '" + address + "' is not an IPv4 address");
    }
    if (ioctl(fd, SIOCSIFADDR, &alias) != 0) {
      const std::string e = os_error("private network namespace: adding " + address + " to lo");
      close(fd);
      return fail(e);
    }
  }
  close(fd);
  return {};
}

}  // namespace dartcatch::aravis
