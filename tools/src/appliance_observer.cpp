#include "appliance_observer.hpp"

#include "dartcatch/rt/pipeline/stereo_pairing.hpp"
#include "dartcatch/shm/camera_stream_counters.hpp"

namespace dartcatch::tools {

std::expected<ApplianceObserver, FindError> ApplianceObserver::find(const std::string& prefix) {
  ApplianceObserver found;
  found.prefix_ = prefix;
  for (int c = 0; c < rt::kMaxCameras; ++c) {
    const std::string name = prefix + "-cam" + std::to_string(c);
    auto o = shm::Observer::observe(name);
    if (!o) {
      if (c > 0 && o.error().kind == shm::ObserveFailure::not_found) break;  // the last camera was c - 1
      // Camera c's segment is still being created: take the ones so far, find_more_cameras() adds it.
      if (c > 0 && o.error().kind == shm::ObserveFailure::not_live) break;
      switch (o.error().kind) {
        case shm::ObserveFailure::not_found:
          return std::unexpected(FindError{FindFailure::no_appliance,
                                           "no appliance is running: no shared-memory segment '" + name +
                                               "' (start `dartcatch run`, or pass --prefix as the appliance's shm.prefix)"});
        case shm::ObserveFailure::not_live:
          return std::unexpected(FindError{FindFailure::no_appliance, "no appliance is running: " + o.error().message});
        case shm::ObserveFailure::incompatible:
          return std::unexpected(FindError{FindFailure::incompatible,
                                           o.error().message + " (the appliance and this dartcatch come from different builds: "
                                                               "run the profiler of the appliance's build)"});
        case shm::ObserveFailure::system:
          return std::unexpected(FindError{FindFailure::other, o.error().message});
      }
    }
    if (c > 0 && o->producer_pid() != found.pid()) break;  // a stale segment of another process
    found.segments_.push_back(std::move(*o));
  }
  return found;
}

bool ApplianceObserver::find_more_cameras() {
  bool added = false;
  while (segments_.size() < static_cast<std::size_t>(rt::kMaxCameras)) {
    auto o = shm::Observer::observe(prefix_ + "-cam" + std::to_string(segments_.size()));
    if (!o || o->producer_pid() != pid()) break;
    segments_.push_back(std::move(*o));
    added = true;
  }
  return added;
}

std::vector<CameraHealth> ApplianceObserver::health() const {
  std::vector<CameraHealth> out;
  for (const shm::Observer& o : segments_) {
    const camera::CameraCounters k = shm::load_stream_counters(o.camera_counters());
    const shm::SegmentCounters& s = o.counters();
    CameraHealth h;
    h.segment = o.name();
    h.frames = k.frames;
    h.incomplete = k.incomplete;
    h.underruns = k.underruns;
    h.sensor_drops = k.sensor_drops;
    h.published = s.published.load(std::memory_order_relaxed);
    h.pool_exhausted_drops = s.pool_exhausted_drops.load(std::memory_order_relaxed);
    h.ring_full_drops = s.ring_full_drops.load(std::memory_order_relaxed);
    out.push_back(h);
  }
  return out;
}

}  // namespace dartcatch::tools
