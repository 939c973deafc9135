// dartcatch demo: sim + replay + eval on a friendly and a wobbly scene, with pictures.
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "cli_args.hpp"
#include "detector_option.hpp"
#include "dartcatch/drivers/sim/cell.hpp"
#include "dartcatch/tools/commands.hpp"
#include "dartcatch/tools/evaluation.hpp"
#include "dartcatch/tools/hit_plot.hpp"
#include "dartcatch/tools/replay_engine.hpp"
#include "progress.hpp"
#include "scene_options.hpp"

namespace dartcatch::tools {

namespace {
int run_scene(const std::filesystem::path& out, const std::string& name, const sim::SceneConfig& scene,
              const PipelineConfig& pipeline) {
  const std::filesystem::path dir = out / name;
  std::printf("\n== %s scene: %d throws, %.0f fps, wobble up to %.0f deg, seed %llu ==\n", name.c_str(), scene.throws,
              scene.fps, scene.wobble_max_deg, static_cast<unsigned long long>(scene.seed));
  std::fflush(stdout);
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
  Progress render_progress("sim " + name + ": rendering frames");
  if (auto w = sim::write_scene_recording(dir, scene, std::ref(render_progress)); !w) {
    std::fprintf(stderr, "dartcatch demo: %s\n", w.error().message.c_str());
    return 1;
  }
  Progress replay_progress("replay " + name + ": triggers");
  auto result = replay_recording(dir, pipeline, std::ref(replay_progress));
  if (!result) {
    std::fprintf(stderr, "dartcatch demo: %s\n", result.error().message.c_str());
    return 1;
  }
  std::fputs(format_replay_counts(*result).c_str(), stdout);
  const std::filesystem::path predictions = out / (name + "-predictions.csv");
  if (auto w = write_predictions(predictions, result->predictions); !w) {
    std::fprintf(stderr, "dartcatch demo: %s\n", w.error().message.c_str());
    return 1;
  }
  const Evaluation ev = evaluate(result->impacts, result->predictions);
  std::fputs(format_evaluation_table(ev).c_str(), stdout);
  const std::filesystem::path svg = out / (name + "-hits.svg");
  char title[160];
  std::snprintf(title, sizeof title, "dartcatch demo, %s scene: %d throws at %.0f fps, wobble up to %.0f deg",
                name.c_str(), scene.throws, scene.fps, scene.wobble_max_deg);
  if (auto w = write_hit_plot_svg(svg, ev, title); !w) {
    std::fprintf(stderr, "dartcatch demo: %s\n", w.error().message.c_str());
    return 1;
  }
  std::ofstream(out / (name + "-summary.json")) << summary_json(ev.summary);
  std::printf("wrote %s, %s\n", predictions.c_str(), svg.c_str());
  return 0;
}
}  // namespace

int run_demo(Args args) {
  std::string out = "dartcatch-demo", detector = "best";
  int throws = 20;
  std::uint64_t seed = 2009;
  double friendly_wobble = 5.0, wobbly_wobble = 30.0, fps = 50.0;
  ArgParser parser("dartcatch demo",
                   "Simulates a friendly scene (wobble <= 5 deg) and a wobbly one (<= 30 deg), replays both\n"
                   "through the pipeline, prints the evaluation tables and writes a picture of the hit\n"
                   "estimates per throw (SVG) for each.");
  parser.option("out", &out, "folder for the recordings, predictions and pictures");
  parser.option("throws", &throws, "throws per scene");
  parser.option("seed", &seed, "random seed");
  parser.option("fps", &fps, "frame rate");
  parser.option("friendly-wobble", &friendly_wobble, "wobble bound of the friendly scene, degrees");
  parser.option("wobbly-wobble", &wobbly_wobble, "wobble bound of the wobbly scene, degrees");
  add_detector_option(parser, &detector);
  if (const int code = parse_or_exit_code(parser, args); code >= 0) return code;
  PipelineConfig pipeline;
  if (!apply_detector_option(detector, "dartcatch demo", pipeline)) return 2;
  if (throws < 1 || throws > 1000) {
    std::fprintf(stderr, "dartcatch demo: --throws must be 1..1000\n");
    return 2;
  }
  sim::SceneConfig friendly;
  friendly.throws = throws;
  friendly.seed = seed;
  friendly.fps = fps;
  friendly.wobble_max_deg = friendly_wobble;
  sim::SceneConfig wobbly = friendly;
  wobbly.seed = seed + 1;
  wobbly.wobble_max_deg = wobbly_wobble;
  for (const sim::SceneConfig* scene : {&friendly, &wobbly}) {
    if (auto valid = validate_scene(*scene); !valid) {
      std::fprintf(stderr, "dartcatch demo: %s\n", valid.error().message.c_str());
      return 2;
    }
  }
  std::error_code ec;
  std::filesystem::create_directories(out, ec);
  if (ec) {
    std::fprintf(stderr, "dartcatch demo: %s: %s\n", out.c_str(), ec.message().c_str());
    return 1;
  }
  if (const int code = run_scene(out, "friendly", friendly, pipeline); code != 0) return code;
  return run_scene(out, "wobbly", wobbly, pipeline);
}

}  // namespace dartcatch::tools
