#pragma once
// The running appliance as `dartcatch latency` sees it: every camera's shm segment
// (<prefix>-cam<N>) observed read-only, the tracker's telemetry ring and the CAN sink's TX ring
// in camera 0's segment.
#include <cstdint>
#include <string>
#include <vector>

#include "dartcatch/shm/observer.hpp"
#include "dartcatch/tools/latency_output.hpp"

namespace dartcatch::tools {

enum class FindFailure { no_appliance, incompatible, other };

struct FindError {
  FindFailure kind;
  std::string message;
};

class ApplianceObserver {
 public:
  // Observes <prefix>-cam0 and every further camera segment that exists.
  static std::expected<ApplianceObserver, FindError> find(const std::string& prefix);
  // Observes camera segments that appeared since (the appliance creates them one by one while
  // it starts). Returns true when one was added.
  bool find_more_cameras();

  const shm::TelemetryRing& telemetry() const { return segments_.front().telemetry(); }
  const shm::CanTxRing& can_tx() const { return segments_.front().can_tx(); }
  const shm::CanTxCounters& can_tx_counters() const { return segments_.front().can_tx_counters(); }
  std::int32_t pid() const { return segments_.front().producer_pid(); }
  int cameras() const { return static_cast<int>(segments_.size()); }
  bool alive() const { return segments_.front().producer_alive(); }
  std::vector<CameraHealth> health() const;

 private:
  std::string prefix_;
  std::vector<shm::Observer> segments_;
};

}  // namespace dartcatch::tools
