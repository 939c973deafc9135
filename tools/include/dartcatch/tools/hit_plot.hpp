#pragma once
// A picture of how the hit estimates evolved per throw, like the paper's Figs. 10-11: one panel
// per throw around its true hit, with the board's rings, every estimate with its 1σ ellipse
// (light = early, dark = late) and the true hit. SVG, so it needs no libraries.
#include <filesystem>
#include <string>

#include "dartcatch/drivers/error.hpp"
#include "dartcatch/tools/evaluation.hpp"

namespace dartcatch::tools {

std::string hit_plot_svg(const Evaluation& evaluation, const std::string& title);
Result<void> write_hit_plot_svg(const std::filesystem::path& file, const Evaluation& evaluation,
                                const std::string& title);

}  // namespace dartcatch::tools
