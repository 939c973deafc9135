#include "dartcatch/tools/replay_engine.hpp"

#include <algorithm>
#include <cstdio>
#include <map>
#include <set>

#include "dartcatch/drivers/recording.hpp"
#include "dartcatch/rt/detector/detector.hpp"
#include "dartcatch/rt/pipeline/detection_message.hpp"
#include "dartcatch/rt/pipeline/setpoint_formation.hpp"

namespace dartcatch::tools {

Result<ReplayResult> replay_recording(const std::filesystem::path& dir, const PipelineConfig& config,
                                      const ReplayProgress& progress, const ReplayTriggerHook& hook,
                                      const ReplayCandidateHook& rewrite) {
  auto recording = read_recording(dir);
  if (!recording) return std::unexpected(recording.error());
  if (recording->cameras.size() < 2) return fail((dir / "recording.yaml").string() + ": replay needs at least two cameras");
  const Recording& rec = *recording;
  return replay_frames(
      rec, [&](std::size_t camera, const FrameRow& row) { return load_frame(dir, rec.cameras[camera], row); }, config,
      progress, hook, rewrite);
}

Result<ReplayResult> replay_frames(const Recording& rec, const FrameLoader& load, const PipelineConfig& config,
                                   const ReplayProgress& progress, const ReplayTriggerHook& hook,
                                   const ReplayCandidateHook& rewrite) {
  if (rec.cameras.size() < 2) return fail("replay needs at least two cameras, the recording has " + std::to_string(rec.cameras.size()));

  std::vector<CameraModel> models;
  int max_w = 0, max_h = 0;
  for (const RecordingCamera& cam : rec.cameras) {
    models.emplace_back(cam.calibration);
    max_w = std::max(max_w, cam.calibration.image_width);
    max_h = std::max(max_h, cam.calibration.image_height);
  }
  rt::StereoTracker tracker(models, config.stereo);
  std::vector<rt::Detector> detectors;
  for (std::size_t c = 0; c < rec.cameras.size(); ++c) {
    detectors.emplace_back(config.detector, max_w, max_h, config.detector_implementation);
  }

  ReplayResult result;
  result.detector = std::string(detectors.front().running());
  ReplayCounts& counts = result.counts;
  // Frames by trigger sequence, per camera.
  std::vector<std::map<std::int64_t, const FrameRow*>> by_seq(rec.cameras.size());
  std::set<std::int64_t> trigger_seqs;
  for (const TriggerRow& t : rec.triggers) trigger_seqs.insert(t.seq);
  for (std::size_t c = 0; c < rec.cameras.size(); ++c) {
    for (const FrameRow& f : rec.cameras[c].frames) {
      if (!trigger_seqs.contains(f.seq)) {
        ++counts.frames_without_trigger;
        continue;
      }
      by_seq[c][f.seq] = &f;
    }
  }

  std::vector<rt::CameraDetections> per_camera(rec.cameras.size());
  std::vector<std::vector<rt::Candidate>> rewritten(rec.cameras.size());
  std::size_t done = 0;
  for (const TriggerRow& trigger : rec.triggers) {
    ++counts.triggers;
    for (std::size_t c = 0; c < rec.cameras.size(); ++c) {
      per_camera[c] = {};
      const auto it = by_seq[c].find(trigger.seq);
      if (it == by_seq[c].end()) {
        ++counts.frames_missing;
        continue;
      }
      const FrameRow& row = *it->second;
      ++counts.frames;
      if (row.status == FrameStatus::missing) {
        ++counts.frames_missing;
        continue;
      }
      if (row.status == FrameStatus::incomplete) {
        ++counts.frames_incomplete;
        continue;
      }
      auto image = load(c, row);
      if (!image) return std::unexpected(image.error());
      // One detector per camera, so its candidates stay valid until this camera's next frame.
      // The live pipeline passes at most kMaxCandidatesPerFrame per frame (its message holds
      // that many; detector.max_candidates may be up to 16): the replay the same.
      const auto all = detectors[c].detect(image->view());
      const auto found = all.first(std::min<std::size_t>(all.size(), rt::kMaxCandidatesPerFrame));
      counts.detections += found.size();
      per_camera[c] = {found, row.t_ns + rec.exposure_ns / 2, true};
      if (rewrite) {
        rewritten[c].assign(found.begin(), found.end());
        rewrite(rec, trigger, c, rewritten[c]);
        per_camera[c].candidates = rewritten[c];
      }
    }
    if (hook) hook(rec, trigger, per_camera);
    const auto predictions = tracker.process(trigger.t_ns, per_camera);
    for (const rt::TrackPrediction& p : predictions) {
      result.predictions.push_back({trigger.t_ns, p.track_id, p.hit.xy.x(), p.hit.xy.y(), p.hit.covariance(0, 0),
                                    p.hit.covariance(0, 1), p.hit.covariance(1, 1), p.hit.t_impact_ns, p.measurements});
    }
    const auto number = static_cast<std::uint32_t>(result.setpoints.size());
    if (auto sp = rt::form_setpoint(predictions, trigger.seq, trigger.t_ns, number)) result.setpoints.push_back(*sp);
    ++done;
    if (progress) progress(done, rec.triggers.size());
  }
  counts.stereo = tracker.stats();
  result.impacts = rec.impacts;
  return result;
}

std::string format_replay_counts(const ReplayResult& result) {
  const ReplayCounts& c = result.counts;
  char line[320];
  std::snprintf(line, sizeof line,
                "replayed %llu triggers: %llu frames, %llu incomplete, %llu missing, %llu without trigger; "
                "%llu candidates (%s detector), %llu 3D measurements, %zu predictions\n",
                static_cast<unsigned long long>(c.triggers), static_cast<unsigned long long>(c.frames),
                static_cast<unsigned long long>(c.frames_incomplete), static_cast<unsigned long long>(c.frames_missing),
                static_cast<unsigned long long>(c.frames_without_trigger),
                static_cast<unsigned long long>(c.detections), result.detector.c_str(),
                static_cast<unsigned long long>(c.stereo.measurements),
                result.predictions.size());
  return line;
}

}  // namespace dartcatch::tools
