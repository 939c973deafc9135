#include "detector_option.hpp"

#include <cstdio>

namespace dartcatch::tools {

void add_detector_option(ArgParser& parser, std::string* name) {
  parser.option("detector", name,
                std::string("detector implementation: ") + std::string(rt::detector_implementation_choices()) +
                    " (all find the same candidates; best = fastest this CPU runs)");
}

bool apply_detector_option(const std::string& name, const char* command, PipelineConfig& config) {
  const auto implementation = rt::parse_detector_implementation(name);
  if (!implementation) {
    std::fprintf(stderr, "%s: --detector %s: unknown, expected one of %s\n", command, name.c_str(),
                 std::string(rt::detector_implementation_choices()).c_str());
    return false;
  }
  config.detector_implementation = *implementation;
  return true;
}

}  // namespace dartcatch::tools
