#pragma once
// A private network namespace for simulated GigE cameras: the calling thread (and every thread
// and child it starts afterwards) gets its own loopback, up, with extra loopback addresses
// (127.0.0.2, ...) so two simulators can each have UDP port 3956. The host's network is not
// touched. Call it before any other thread exists (it moves the calling thread only). Needs
// root, or unprivileged user namespaces.
#include <string>
#include <vector>

#include "dartcatch/drivers/error.hpp"

namespace dartcatch::aravis {

Result<void> enter_private_network(const std::vector<std::string>& extra_loopback_addresses);

}  // namespace dartcatch::aravis
