#pragma once
// The keys of the run configuration file, one table: each entry knows how to read its value
// from the file (type and range checked), write it back, and check it in a RunConfig however
// that was made. load_run_config, validate_run_config and format_run_config all walk this table,
// so a key cannot be readable but not writable, or writable but unchecked.
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "dartcatch/drivers/yaml_subset.hpp"
#include "dartcatch/tools/run_config.hpp"

namespace dartcatch::tools::run_config_detail {

struct KeySpec {
  std::string name;  // dotted path: "sim.fps", "robot.thread.priority"
  // Reads the node into the configuration; the message (without file and line) on a wrong
  // type or an out-of-range value.
  std::function<std::optional<std::string>(const YamlNode&, RunConfig&)> read;
  // The value as it is written in the file ("100", "[0, 1]", "\"sim\""); nullopt when the key
  // has nothing to say for this configuration (a per-worker CPU list beyond the configured ones).
  std::function<std::optional<std::string>(const RunConfig&)> write;
  // Range problem of the value in `config`, naming the key; nullopt when it is fine.
  std::function<std::optional<std::string>(const RunConfig&)> check;
};

// In file order: top-level keys first, then the sections in a fixed order.
std::span<const KeySpec> key_specs();

// Problems no single key shows (speed_min > speed_max, ...). `keys` are the keys involved, the
// likeliest culprit first: the loader reports the line of the first one the file sets.
struct Problem {
  std::vector<std::string> keys;
  std::string message;
};
std::optional<Problem> cross_key_problem(const RunConfig& config);

}  // namespace dartcatch::tools::run_config_detail
