#pragma once
// Scene options shared by `dartcatch sim` and `dartcatch demo`.
#include "cli_args.hpp"
#include "dartcatch/drivers/error.hpp"
#include "dartcatch/drivers/sim/scene.hpp"

namespace dartcatch::tools {

void add_scene_options(ArgParser& parser, sim::SceneConfig& scene);
Result<void> validate_scene(const sim::SceneConfig& scene);

}  // namespace dartcatch::tools
