#pragma once
// Configuration of the live pipeline (rt/pipeline): its stages, their threads and capacities.
// Defaults are the embedded box's; `dartcatch run --config FILE` overrides them
// (docs/configuration.md).
#include <cstdint>
#include <string>

#include "dartcatch/drivers/trigger/trigger_event_log.hpp"
#include <vector>

#include "dartcatch/rt/detector/detector.hpp"
#include "dartcatch/rt/detector/detector_config.hpp"
#include "dartcatch/rt/runtime/realtime.hpp"
#include "dartcatch/rt/stereo_tracker.hpp"

namespace dartcatch::rt {

// Prediction-driven partial readout (docs/pipeline.md, "ROI").
struct RoiConfig {
  bool enabled = true;
  // Fixed window size: cameras move a window's offset on the fly but usually must stop
  // streaming to change its size.
  int width = 128;
  int height = 128;
  double sigma_scale = 3.0;   // the window must hold the predicted position's n-sigma ellipse
  double margin_px = 8.0;     // plus the dart's projected half length plus this
  int lost_after_frames = 2;  // windowed frames in a row without a candidate -> full frame
};

struct PairingConfig {
  // How long the tracker waits for a trigger's missing partner frame after the first one
  // arrived; then it goes on with what it has (docs/pipeline.md, "Pairing"). A partner that is
  // really missing costs no wait (a newer complete trigger releases the lone frame at once),
  // so this only has to outlast a stalled thread: this VM stalls threads for several ms a few
  // times a minute, which 4 ms did not outlast.
  std::int64_t max_wait_ns = 15'000'000;
  // While a trigger waits for its partner, the tracker polls for it this long before it sleeps:
  // the partner usually comes within tens of µs, and a futex wake-up costs about as much on
  // this VM (docs/pipeline.md, "Latency").
  std::int64_t spin_ns = 300'000;
};

struct LivePipelineConfig {
  DetectorConfig detector{};
  DetectorImplementation detector_implementation = DetectorImplementation::best;
  StereoConfig stereo{};
  RoiConfig roi{};
  PairingConfig pairing{};
  int detector_workers = 2;
  // A worker knows when its next frame is due (the trigger period); it sleeps until this long
  // before, then polls, so that frame does not wait for a wake-up (tens of µs on a VM); 0: it
  // always sleeps until rung (docs/pipeline.md, "Latency").
  std::int64_t wake_ahead_ns = 150'000;
  ThreadPlacement capture{"dc-capture", 80, {}};   // one such thread per camera
  // Workers above the tracker: the tracker polls briefly for a partner frame, and that poll
  // must never keep a worker off its CPU (docs/pipeline.md, "Threads").
  ThreadPlacement detector_thread{"dc-detect", 75, {}};
  std::vector<std::vector<int>> worker_cpus;        // per worker; missing entries: detector_thread.cpus
  ThreadPlacement tracker{"dc-tracker", 70, {}};
  std::uint32_t pool_slots = 16;                    // frame slots per camera segment
  std::string shm_prefix = "/dartcatch";            // segments <prefix>-cam<N>
  // The trigger source's recent events (filled by a trigger::TriggerPump; must outlive the
  // pipeline): released triggers are matched against them and take their time from them
  // (docs/trigger.md). Null: the cameras' trigger times alone.
  const trigger::TriggerEventLog* trigger_log = nullptr;
  std::int64_t trigger_match_tolerance_ns = 0;      // 0: a quarter of the trigger period
  // Entries of the tracker's frame log (rt/pipeline/frame_log.hpp), allocated by create():
  // per processed trigger one per camera, plus one per late frame. 0: none kept (each counted
  // as overflowed). Set by the run from its length (tools/live_run.cpp), not a file key.
  std::size_t frame_log_capacity = 0;
};

}  // namespace dartcatch::rt
