#pragma once
// The --detector option shared by the commands that run the detector.
#include <string>

#include "cli_args.hpp"
#include "dartcatch/tools/pipeline_config.hpp"

namespace dartcatch::tools {

void add_detector_option(ArgParser& parser, std::string* name);
// Sets config.detector_implementation from the option's value; false (after printing what is
// wrong, prefixed by `command`) for an unknown name.
bool apply_detector_option(const std::string& name, const char* command, PipelineConfig& config);

}  // namespace dartcatch::tools
