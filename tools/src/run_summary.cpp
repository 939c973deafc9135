#include "dartcatch/tools/run_summary.hpp"

#include <cstdio>
#include <fstream>

namespace dartcatch::tools {

StageSummary summarise(const rt::LatencyHistogram& h) {
  return StageSummary{h.percentile_us(0.5), h.percentile_us(0.99), h.max_us(), h.count()};
}

std::string format_status_line(double seconds, int throws, int catches, const rt::PipelineCounters& c,
                               std::uint64_t dropped, double p50_us, double p99_us) {
  const std::uint64_t frames = c.windowed_frames + c.full_frames;
  char line[320];
  std::snprintf(line, sizeof line,
                "t %6.1f s | throws %d caught %d | frames %llu dropped %llu incomplete %llu | setpoints %llu | "
                "ROI %3.0f %% | complete->setpoint p50 %.0f us p99 %.0f us",
                seconds, throws, catches, static_cast<unsigned long long>(c.frames_captured),
                static_cast<unsigned long long>(dropped), static_cast<unsigned long long>(c.frames_incomplete),
                static_cast<unsigned long long>(c.setpoints),
                frames == 0 ? 0.0 : 100.0 * static_cast<double>(c.windowed_frames) / static_cast<double>(frames),
                p50_us, p99_us);
  return line;
}

namespace {

void stage_line(std::string& out, const char* name, const StageSummary& s) {
  char line[160];
  std::snprintf(line, sizeof line, "  %-34s %9.1f %9.1f %9.1f %9llu\n", name, s.median_us, s.p99_us, s.max_us,
                static_cast<unsigned long long>(s.count));
  out += line;
}

void stage_json(std::FILE* f, const char* name, const StageSummary& s, bool last) {
  std::fprintf(f, "    \"%s\": {\"median_us\": %.3f, \"p99_us\": %.3f, \"max_us\": %.3f, \"count\": %llu}%s\n", name,
               s.median_us, s.p99_us, s.max_us, static_cast<unsigned long long>(s.count), last ? "" : ",");
}

}  // namespace

std::string format_summary(const RunSummary& s) {
  char throws[200];
  const double caught_pct = s.throws == 0 ? 0.0 : 100.0 * s.catches / s.throws;
  if (s.robot_over_can) {
    std::snprintf(throws, sizeof throws, "throws %d, caught by the robot over CAN %d (%.0f %%); %llu setpoints\n",
                  s.throws, s.catches, caught_pct, static_cast<unsigned long long>(s.setpoints));
  } else {
    std::snprintf(throws, sizeof throws, "throws %d, tracked %d, caught by the simulated robot %d (%.0f %%); %llu setpoints\n",
                  s.throws, s.throws_tracked, s.catches, caught_pct, static_cast<unsigned long long>(s.setpoints));
  }
  const std::string throws_line = throws;
  char head[1400];
  std::snprintf(head, sizeof head,
                "run: %.1f s, %llu triggers per camera, %llu frames (%llu dropped, %llu incomplete)\n"
                "%s"
                "ROI: %.0f %% of frames windowed, %.0f pixels per windowed frame vs %.0f per full frame (%.1fx fewer)\n"
                "ROI engaged %llu times, at most %d frames after a track start\n"
                "accounting: %llu triggers processed (%llu without every camera); dropped: %llu by the cameras, "
                "%llu without a free buffer, %llu in transport, %llu late, %llu with a full pairing table\n"
                "allocations on hot threads after warm-up: %s\n",
                s.seconds, static_cast<unsigned long long>(s.triggers), static_cast<unsigned long long>(s.frames),
                static_cast<unsigned long long>(s.frames_dropped), static_cast<unsigned long long>(s.frames_incomplete),
                throws_line.c_str(), 100.0 * s.roi_fraction, s.pixels_per_frame_roi,
                s.pixels_per_frame_full,
                s.pixels_per_frame_roi > 0 ? s.pixels_per_frame_full / s.pixels_per_frame_roi : 0.0,
                static_cast<unsigned long long>(s.roi_engagements), s.roi_engage_frames_max,
                static_cast<unsigned long long>(s.triggers_processed), static_cast<unsigned long long>(s.triggers_partial),
                static_cast<unsigned long long>(s.camera_drops), static_cast<unsigned long long>(s.camera_underruns),
                static_cast<unsigned long long>(s.transport_lost), static_cast<unsigned long long>(s.frames_late),
                static_cast<unsigned long long>(s.frames_pairing_overflow),
                s.allocations_counted ? std::to_string(s.allocations_after_warmup).c_str() : "not counted");
  std::string out = head;
  {
    const camera::CameraCounters& k = s.stream;
    char stream[400];
    std::snprintf(stream, sizeof stream,
                  "camera streams (shm counters): %llu frames, %llu incomplete (%llu missing packets, %llu timed out); "
                  "packets: %llu missing, %llu resent, %llu without a buffer; control lost %llu times, %llu reconnects\n",
                  static_cast<unsigned long long>(k.frames), static_cast<unsigned long long>(k.incomplete),
                  static_cast<unsigned long long>(k.incomplete_missing_packets), static_cast<unsigned long long>(k.incomplete_timeouts),
                  static_cast<unsigned long long>(k.missing_packets), static_cast<unsigned long long>(k.resent_packets),
                  static_cast<unsigned long long>(k.underrun_packets), static_cast<unsigned long long>(k.control_lost),
                  static_cast<unsigned long long>(k.reconnects));
    out += stream;
  }
  if (s.trigger_source) {
    char trig[300];
    std::snprintf(trig, sizeof trig,
                  "trigger events: %llu matched by frames (%llu logged only after their frames were processed); %llu triggers with frames but no event, %llu events without frames, "
                  "%llu with a different time than the frames'\n",
                  static_cast<unsigned long long>(s.trigger_events_matched), static_cast<unsigned long long>(s.trigger_events_matched_late),
                  static_cast<unsigned long long>(s.triggers_without_event), static_cast<unsigned long long>(s.trigger_events_without_frames),
                  static_cast<unsigned long long>(s.trigger_time_mismatches));
    out += trig;
  }
  if (s.robot_over_can) {
    char can[400];
    std::snprintf(can, sizeof can,
                  "CAN: %llu setpoint frames sent, %llu refused by a full queue, %llu replaced, %llu failed (%llu of them expired); "
                  "%llu heartbeats; %llu robot status frames (%llu rejected); %llu error frames\n"
                  "robot over CAN reports %d throws, %d caught (modulo 64)\n",
                  static_cast<unsigned long long>(s.can_sent), static_cast<unsigned long long>(s.can_queue_full),
                  static_cast<unsigned long long>(s.can_replaced), static_cast<unsigned long long>(s.can_failed),
                  static_cast<unsigned long long>(s.can_expired), static_cast<unsigned long long>(s.can_heartbeats), static_cast<unsigned long long>(s.can_robot_status),
                  static_cast<unsigned long long>(s.can_robot_status_rejected),
                  static_cast<unsigned long long>(s.can_error_frames), s.robot_reported_throws, s.robot_reported_catches);
    out += can;
  }
  out += "latency (us)                           median       p99       max     count\n";
  stage_line(out, "frame complete -> worker has it", s.complete_to_worker);
  stage_line(out, "frame complete -> detection", s.complete_to_detection);
  stage_line(out, "detection -> track update", s.detection_to_track);
  stage_line(out, "track update -> setpoint", s.track_to_setpoint);
  stage_line(out, "frame complete -> setpoint", s.complete_to_setpoint);
  stage_line(out, "frame complete -> setpoint (ROI)", s.complete_to_setpoint_roi);
  stage_line(out, "trigger -> setpoint", s.trigger_to_setpoint);
  if (s.robot_over_can) stage_line(out, "trigger -> CAN TX timestamp", s.trigger_to_can_tx);
  return out;
}

Result<void> write_summary_json(const std::filesystem::path& file, const RunSummary& s) {
  std::FILE* f = std::fopen(file.c_str(), "w");
  if (f == nullptr) return fail(file.string() + ": cannot write the summary");
  std::fprintf(f, "{\n");
  std::fprintf(f, "  \"seconds\": %.3f,\n  \"triggers\": %llu,\n  \"frames\": %llu,\n  \"frames_dropped\": %llu,\n",
               s.seconds, static_cast<unsigned long long>(s.triggers), static_cast<unsigned long long>(s.frames),
               static_cast<unsigned long long>(s.frames_dropped));
  std::fprintf(f, "  \"frames_incomplete\": %llu,\n  \"throws\": %d,\n  \"throws_tracked\": %d,\n  \"setpoints\": %llu,\n",
               static_cast<unsigned long long>(s.frames_incomplete), s.throws, s.throws_tracked,
               static_cast<unsigned long long>(s.setpoints));
  std::fprintf(f, "  \"catches\": %d,\n", s.catches);
  if (s.robot_over_can) {
    std::fprintf(f, "  \"can\": {\"sent\": %llu, \"queue_full\": %llu, \"replaced\": %llu, \"failed\": %llu, "
                 "\"robot_status\": %llu, \"robot_status_rejected\": %llu, \"robot_throws\": %d, \"robot_catches\": %d},\n",
                 static_cast<unsigned long long>(s.can_sent), static_cast<unsigned long long>(s.can_queue_full),
                 static_cast<unsigned long long>(s.can_replaced), static_cast<unsigned long long>(s.can_failed),
                 static_cast<unsigned long long>(s.can_robot_status),
                 static_cast<unsigned long long>(s.can_robot_status_rejected), s.robot_reported_throws,
                 s.robot_reported_catches);
  }
  std::fprintf(f, "  \"triggers_processed\": %llu,\n  \"triggers_partial\": %llu,\n  \"frames_paired\": %llu,\n",
               static_cast<unsigned long long>(s.triggers_processed), static_cast<unsigned long long>(s.triggers_partial),
               static_cast<unsigned long long>(s.frames_paired));
  std::fprintf(f, "  \"dropped\": {\"camera\": %llu, \"no_buffer\": %llu, \"transport\": %llu, \"late\": %llu, \"pairing_overflow\": %llu},\n",
               static_cast<unsigned long long>(s.camera_drops), static_cast<unsigned long long>(s.camera_underruns),
               static_cast<unsigned long long>(s.transport_lost), static_cast<unsigned long long>(s.frames_late),
               static_cast<unsigned long long>(s.frames_pairing_overflow));
  std::fprintf(f, "  \"discarded_at_stop\": %llu,\n", static_cast<unsigned long long>(s.discarded_at_stop));
  if (s.trigger_source) {
    std::fprintf(f, "  \"trigger\": {\"events_matched\": %llu, \"events_matched_late\": %llu, \"triggers_without_event\": %llu, \"events_without_frames\": %llu, "
                 "\"time_mismatches\": %llu},\n",
                 static_cast<unsigned long long>(s.trigger_events_matched), static_cast<unsigned long long>(s.trigger_events_matched_late),
                 static_cast<unsigned long long>(s.triggers_without_event), static_cast<unsigned long long>(s.trigger_events_without_frames),
                 static_cast<unsigned long long>(s.trigger_time_mismatches));
  }
  std::fprintf(f, "  \"stream\": {\"frames\": %llu, \"incomplete\": %llu, \"incomplete_missing_packets\": %llu, "
               "\"incomplete_timeouts\": %llu, \"missing_packets\": %llu, \"resent_packets\": %llu, \"underrun_packets\": %llu, "
               "\"control_lost\": %llu, \"reconnects\": %llu},\n",
               static_cast<unsigned long long>(s.stream.frames), static_cast<unsigned long long>(s.stream.incomplete),
               static_cast<unsigned long long>(s.stream.incomplete_missing_packets),
               static_cast<unsigned long long>(s.stream.incomplete_timeouts), static_cast<unsigned long long>(s.stream.missing_packets),
               static_cast<unsigned long long>(s.stream.resent_packets), static_cast<unsigned long long>(s.stream.underrun_packets),
               static_cast<unsigned long long>(s.stream.control_lost), static_cast<unsigned long long>(s.stream.reconnects));
  std::fprintf(f, "  \"roi_engagements\": %llu,\n  \"roi_engage_frames_max\": %d,\n",
               static_cast<unsigned long long>(s.roi_engagements), s.roi_engage_frames_max);
  if (s.allocations_counted) {
    std::fprintf(f, "  \"allocations_after_warmup\": %llu,\n", static_cast<unsigned long long>(s.allocations_after_warmup));
  } else {
    std::fprintf(f, "  \"allocations_after_warmup\": null,\n");
  }
  std::fprintf(f, "  \"pixels_per_frame\": {\"roi\": %.1f, \"full_frame\": %.1f},\n  \"roi_fraction\": %.4f,\n",
               s.pixels_per_frame_roi, s.pixels_per_frame_full, s.roi_fraction);
  std::fprintf(f, "  \"latency_us\": {\n");
  stage_json(f, "frame_complete_to_worker", s.complete_to_worker, false);
  stage_json(f, "frame_complete_to_detection", s.complete_to_detection, false);
  stage_json(f, "detection_to_track_update", s.detection_to_track, false);
  stage_json(f, "track_update_to_setpoint", s.track_to_setpoint, false);
  stage_json(f, "frame_complete_to_setpoint", s.complete_to_setpoint, false);
  stage_json(f, "frame_complete_to_setpoint_roi", s.complete_to_setpoint_roi, false);
  stage_json(f, "trigger_to_setpoint", s.trigger_to_setpoint, !s.robot_over_can);
  if (s.robot_over_can) stage_json(f, "trigger_to_can_tx", s.trigger_to_can_tx, true);
  std::fprintf(f, "  }\n}\n");
  const bool ok = std::fclose(f) == 0;
  if (!ok) return fail(file.string() + ": write failed");
  return {};
}

}  // namespace dartcatch::tools
