// Human-readable and JSON renderings of an Evaluation.
#include <cstdio>
#include <string>

#include "dartcatch/tools/evaluation.hpp"

namespace dartcatch::tools {

namespace {
std::string cell(const std::optional<double>& v, const char* format, double scale = 1.0) {
  if (!v) return "-";
  char buf[32];
  std::snprintf(buf, sizeof buf, format, *v * scale);
  return buf;
}

void append(std::string& out, const char* format, auto... args) {
  char buf[256];
  std::snprintf(buf, sizeof buf, format, args...);
  out += buf;
}
}  // namespace

std::string format_evaluation_table(const Evaluation& ev) {
  std::string out;
  out += "throw  track  last err  err@100ms  err@150ms  first lead  last lead  t err  meas   NEES\n";
  out += "                  (cm)       (cm)       (cm)        (ms)       (ms)   (ms)\n";
  for (const ThrowEvaluation& t : ev.throws) {
    if (t.track == 0) {
      append(out, "%5d      -  not tracked\n", t.throw_id);
      continue;
    }
    append(out, "%5d  %5d  %8s  %9s  %9s  %10s  %9s  %5s  %4d  %5s\n", t.throw_id, t.track,
           cell(t.last_error_m, "%.2f", 100.0).c_str(), cell(t.error_100ms_m, "%.2f", 100.0).c_str(),
           cell(t.error_150ms_m, "%.2f", 100.0).c_str(), cell(t.first_lead_ms, "%.0f").c_str(),
           cell(t.last_lead_ms, "%.0f").c_str(), cell(t.last_time_error_ms, "%+.1f").c_str(), t.measurements,
           cell(t.last_nees, "%.2f").c_str());
  }
  if (!ev.false_track_ids.empty()) {
    out += "false tracks (ids):";
    for (int id : ev.false_track_ids) append(out, " %d", id);
    out += "\n";
  }
  out += "\n";
  out += format_summary(ev.summary);
  return out;
}

std::string format_summary(const EvaluationSummary& s) {
  std::string out;
  append(out, "throws tracked: %d of %d    false tracks: %d (%d of them a second track of a tracked throw)\n",
         s.tracked, s.throws, s.false_tracks, s.duplicate_tracks);
  out += "                               median     p90      n\n";
  const auto row = [&](const char* name, const Percentiles& p, const char* unit) {
    append(out, "  %-26s %7.2f %7.2f  %5d  %s\n", name, p.median, p.p90, p.count, unit);
  };
  row("last estimate error", s.last_error_cm, "cm");
  row("error >= 100 ms before", s.error_100ms_cm, "cm");
  row("error >= 150 ms before", s.error_150ms_cm, "cm");
  row("first estimate lead time", s.first_lead_ms, "ms before impact");
  row("impact time error |last|", s.last_time_error_ms, "ms");
  row("measurements used", s.measurements, "");
  append(out, "  last estimate NEES mean %.2f (2 if honest), inside 1-sigma ellipse %.0f %% (39 %% if Gaussian)\n",
         s.mean_last_nees, s.inside_1sigma * 100.0);
  return out;
}

std::string summary_json(const EvaluationSummary& s) {
  std::string out = "{\n";
  append(out, "  \"throws\": %d, \"tracked\": %d, \"false_tracks\": %d, \"duplicate_tracks\": %d,\n", s.throws,
         s.tracked, s.false_tracks, s.duplicate_tracks);
  const auto pct = [&](const char* name, const Percentiles& p, bool last) {
    append(out, "  \"%s\": {\"median\": %.6g, \"p90\": %.6g, \"n\": %d}%s\n", name, p.median, p.p90, p.count,
           last ? "" : ",");
  };
  pct("last_error_cm", s.last_error_cm, false);
  pct("error_100ms_cm", s.error_100ms_cm, false);
  pct("error_150ms_cm", s.error_150ms_cm, false);
  pct("first_lead_ms", s.first_lead_ms, false);
  pct("measurements", s.measurements, false);
  pct("last_time_error_ms", s.last_time_error_ms, false);
  append(out, "  \"mean_last_nees\": %.6g, \"inside_1sigma\": %.6g\n}\n", s.mean_last_nees, s.inside_1sigma);
  return out;
}

}  // namespace dartcatch::tools
