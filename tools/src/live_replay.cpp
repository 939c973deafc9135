// The offline replay of a live run on the simulated cell: its frame log as a recording whose
// pixels are rendered again, replayed by the replay engine.
#include "dartcatch/tools/live_replay.hpp"

#include <map>
#include <optional>
#include <utility>

#include "dartcatch/drivers/sim/renderer.hpp"
#include "live_cell.hpp"

namespace dartcatch::tools {

namespace {

std::string where(const rt::FrameLogEntry& e) {
  return "frame log: trigger " + std::to_string(e.trigger_sequence) + ", camera " + std::to_string(e.camera);
}

}  // namespace

LiveFrameUse count_frame_use(const LiveRunRecord& record) {
  LiveFrameUse n;
  std::int64_t previous = -1;
  bool any = false;
  for (const rt::FrameLogEntry& e : record.frames) {
    switch (e.use) {
      case rt::FrameUse::used: ++n.used; break;
      case rt::FrameUse::incomplete: ++n.incomplete; break;
      case rt::FrameUse::missing: ++n.missing; break;
      case rt::FrameUse::late: ++n.late; continue;
    }
    if (!any || e.trigger_sequence != previous) ++n.triggers;
    previous = e.trigger_sequence;
    any = true;
  }
  return n;
}

Result<Recording> recording_of_live_run(const RunConfig& config, const LiveRunRecord& record) {
  if (!record.simulated_cell) return fail("offline replay of a live run: only a run on the simulated cell (cameras: sim) can be rendered again");
  if (record.frames_not_kept > 0 || record.setpoints_not_kept > 0) {
    return fail("offline replay of a live run: the run's record is incomplete (" + std::to_string(record.frames_not_kept) +
                " frame-log entries, " + std::to_string(record.setpoints_not_kept) + " setpoints not kept)");
  }
  const SimCellScene scene = sim_cell_scene(config);
  Recording rec;
  for (std::size_t c = 0; c < scene.rig.size(); ++c) rec.cameras.push_back({"sim" + std::to_string(c), scene.rig[c], {}});
  const std::size_t cameras = rec.cameras.size();
  std::vector<bool> seen(cameras, false);  // cameras of the current trigger
  // The trigger just completed must have an entry for every camera.
  auto camera_without_entry = [&]() -> std::optional<std::string> {
    for (std::size_t c = 0; c < cameras && !rec.triggers.empty(); ++c) {
      if (!seen[c]) return "frame log: trigger " + std::to_string(rec.triggers.back().seq) + " has no entry for camera " + std::to_string(c);
    }
    return std::nullopt;
  };
  bool exposure_known = false;
  for (const rt::FrameLogEntry& e : record.frames) {
    if (e.use == rt::FrameUse::late) continue;
    if (e.camera < 0 || static_cast<std::size_t>(e.camera) >= cameras) return fail(where(e) + ": no such camera in the rig");
    if (rec.triggers.empty() || rec.triggers.back().seq != e.trigger_sequence) {
      if (!rec.triggers.empty() && e.trigger_sequence <= rec.triggers.back().seq) {
        return fail(where(e) + ": out of order (after trigger " + std::to_string(rec.triggers.back().seq) + ")");
      }
      if (auto gap = camera_without_entry()) return fail(*gap);
      rec.triggers.push_back({e.trigger_sequence, e.trigger_ns});
      seen.assign(cameras, false);
    }
    const auto c = static_cast<std::size_t>(e.camera);
    if (seen[c]) return fail(where(e) + ": twice");
    seen[c] = true;
    FrameRow row;
    row.seq = e.trigger_sequence;
    row.status = e.use == rt::FrameUse::used ? FrameStatus::ok
                 : e.use == rt::FrameUse::incomplete ? FrameStatus::incomplete
                                                      : FrameStatus::missing;
    if (row.status != FrameStatus::missing) {
      row.t_ns = e.exposure_start_ns + e.time_shift_ns;
      row.roi_x = e.window.x;
      row.roi_y = e.window.y;
      row.width = e.window.width;
      row.height = e.window.height;
      if (!exposure_known) {
        rec.exposure_ns = e.exposure_ns;
        exposure_known = true;
      } else if (e.exposure_ns != rec.exposure_ns) {
        return fail(where(e) + ": exposure " + std::to_string(e.exposure_ns) + " ns, earlier frames " + std::to_string(rec.exposure_ns) + " ns");
      }
    }
    rec.cameras[c].frames.push_back(row);
  }
  if (auto gap = camera_without_entry()) return fail(*gap);
  return rec;
}

Result<ReplayResult> replay_live_run(const RunConfig& config, const LiveRunRecord& record) {
  auto recording = recording_of_live_run(config, record);
  if (!recording) return std::unexpected(recording.error());
  // The camera's own exposure start, to render at: the row's time less the trigger's shift.
  std::map<std::int64_t, std::int64_t> shift_of_trigger;
  for (const rt::FrameLogEntry& e : record.frames) {
    if (e.use != rt::FrameUse::late) shift_of_trigger[e.trigger_sequence] = e.time_shift_ns;
  }
  const SimCellScene scene = sim_cell_scene(config);
  // As the live cell builds it (live_cell.cpp): same scene, geometry, rig and throws.
  const sim::Renderer renderer(scene.scene, sim::DartGeometry{}, scene.rig, scene.throws);
  const FrameLoader render = [&](std::size_t camera, const FrameRow& row) -> Result<BayerImage> {
    const auto shift = shift_of_trigger.find(row.seq);
    if (shift == shift_of_trigger.end()) return fail("offline replay of a live run: trigger " + std::to_string(row.seq) + " is not in the frame log");
    const std::int64_t exposure_start = row.t_ns - shift->second;
    return renderer.render(static_cast<int>(camera), row.seq, exposure_start - record.epoch_ns, scene.scene.exposure_ns,
                           sim::Window{row.roi_x, row.roi_y, row.width, row.height}, scene.throws);
  };
  const PipelineConfig pipeline{config.pipeline.detector, config.pipeline.detector_implementation, config.pipeline.stereo};
  return replay_frames(*recording, render, pipeline);
}

}  // namespace dartcatch::tools
