// dartcatch sim: render a simulated stereo dart cell into a recording.
#include <cstdio>

#include "cli_args.hpp"
#include "dartcatch/drivers/sim/cell.hpp"
#include "dartcatch/tools/commands.hpp"
#include "progress.hpp"
#include "scene_options.hpp"

namespace dartcatch::tools {

int run_sim(Args args) {
  std::string out;
  sim::SceneConfig scene;
  ArgParser parser("dartcatch sim", "Renders a simulated stereo dart cell (throws, cameras, hardware triggers)\n"
                                    "and writes it as a recording (docs/recording-format.md).");
  parser.option("out", &out, "recording folder to write (required)");
  add_scene_options(parser, scene);
  if (const int code = parse_or_exit_code(parser, args); code >= 0) return code;
  if (out.empty()) {
    std::fprintf(stderr, "dartcatch sim: --out DIR is required (see dartcatch sim --help)\n");
    return 2;
  }
  if (auto valid = validate_scene(scene); !valid) {
    std::fprintf(stderr, "dartcatch sim: %s\n", valid.error().message.c_str());
    return 2;
  }
  Progress progress("sim: rendering frames");
  if (auto written = sim::write_scene_recording(out, scene, std::ref(progress)); !written) {
    std::fprintf(stderr, "dartcatch sim: %s\n", written.error().message.c_str());
    return 1;
  }
  std::printf("wrote %s: %d throws, %d cameras, %.0f fps\n", out.c_str(), scene.throws, scene.cameras, scene.fps);
  return 0;
}

}  // namespace dartcatch::tools
