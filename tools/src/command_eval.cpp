// dartcatch eval: score a predictions file against a recording's true impacts.
#include <cstdio>
#include <fstream>

#include "cli_args.hpp"
#include "dartcatch/drivers/recording.hpp"
#include "dartcatch/tools/commands.hpp"
#include "dartcatch/tools/evaluation.hpp"
#include "dartcatch/tools/hit_plot.hpp"

namespace dartcatch::tools {

int run_eval(Args args) {
  std::string dir, file, json, svg;
  ArgParser parser("dartcatch eval", "Per throw: error of the last estimate before impact, of the estimates >= 100 ms\n"
                                     "and >= 150 ms before impact, lead time of the first estimate, measurements\n"
                                     "used; false tracks; then median and 90th percentile (docs/evaluation.md).");
  parser.positional("DIR", &dir, "recording folder with impacts.csv");
  parser.positional("FILE", &file, "predictions CSV written by dartcatch replay");
  parser.option("json", &json, "also write the summary as JSON to this file");
  parser.option("svg", &svg, "also write the picture of the estimates per throw to this SVG file");
  if (const int code = parse_or_exit_code(parser, args); code >= 0) return code;

  auto recording = read_recording(dir);
  if (!recording) {
    std::fprintf(stderr, "dartcatch eval: %s\n", recording.error().message.c_str());
    return 1;
  }
  if (recording->impacts.empty()) {
    std::fprintf(stderr, "dartcatch eval: %s/impacts.csv: no true impacts to evaluate against\n", dir.c_str());
    return 1;
  }
  auto predictions = read_predictions(file);
  if (!predictions) {
    std::fprintf(stderr, "dartcatch eval: %s\n", predictions.error().message.c_str());
    return 1;
  }
  const Evaluation ev = evaluate(recording->impacts, *predictions);
  std::fputs(format_evaluation_table(ev).c_str(), stdout);
  if (!json.empty()) {
    std::ofstream out(json);
    out << summary_json(ev.summary);
    if (!out) {
      std::fprintf(stderr, "dartcatch eval: %s: write failed\n", json.c_str());
      return 1;
    }
  }
  if (!svg.empty()) {
    if (auto w = write_hit_plot_svg(svg, ev, "dartcatch eval " + dir); !w) {
      std::fprintf(stderr, "dartcatch eval: %s\n", w.error().message.c_str());
      return 1;
    }
  }
  return 0;
}

}  // namespace dartcatch::tools
