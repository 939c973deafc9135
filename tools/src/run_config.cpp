// The run configuration file: reading (over the defaults), checking and writing it back. The
// keys themselves live in run_config_keys.cpp.
#include "dartcatch/tools/run_config.hpp"

#include <algorithm>
#include <fstream>
#include <map>
#include <sstream>
#include <string_view>
#include <system_error>

#include "dartcatch/drivers/yaml_subset.hpp"
#include "run_config_keys.hpp"
#include "scene_options.hpp"

namespace dartcatch::tools {

namespace {

using run_config_detail::key_specs;
using run_config_detail::KeySpec;

std::string at(const std::filesystem::path& file, int line, std::string_view what) {
  std::string message = file.string();
  if (line > 0) message += ":" + std::to_string(line);
  return message + ": " + std::string(what);
}

bool starts_with_section(std::string_view name, std::string_view prefix) {
  return prefix.empty() || (name.size() > prefix.size() && name.substr(0, prefix.size()) == prefix &&
                            name[prefix.size()] == '.');
}

// The names directly below `prefix` ("" for the top level), in table order: "fps", "thread", ...
std::vector<std::string> children_of(std::string_view prefix) {
  std::vector<std::string> names;
  for (const KeySpec& spec : key_specs()) {
    if (!starts_with_section(spec.name, prefix)) continue;
    const std::string_view rest = std::string_view(spec.name).substr(prefix.empty() ? 0 : prefix.size() + 1);
    const std::string child(rest.substr(0, rest.find('.')));
    if (std::find(names.begin(), names.end(), child) == names.end()) names.push_back(child);
  }
  return names;
}

const KeySpec* find_spec(std::string_view name) {
  for (const KeySpec& spec : key_specs()) {
    if (spec.name == name) return &spec;
  }
  return nullptr;
}

std::string join(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& name : names) {
    if (!out.empty()) out += ", ";
    out += name;
  }
  return out;
}

class Loader {
 public:
  Loader(const std::filesystem::path& file, RunConfig& config) : file_(file), config_(config) {}

  Result<void> section(const YamlNode& mapping, const std::string& prefix) {
    const std::vector<std::string> known = children_of(prefix);
    for (const YamlNode& child : mapping.children) {
      const std::string name = prefix.empty() ? child.key : prefix + "." + child.key;
      if (std::find(known.begin(), known.end(), child.key) == known.end()) {
        return fail(at(file_, child.line, "unknown key '" + name + "' (known: " + join(known) + ")"));
      }
      lines_[name] = child.line;
      if (const KeySpec* spec = find_spec(name)) {
        if (auto problem = spec->read(child, config_)) return fail(at(file_, child.line, *problem));
        continue;
      }
      // Not a key itself, so a section: indented keys below it (or nothing, "robot:" alone).
      if (child.kind == YamlNode::Kind::mapping) {
        if (auto nested = section(child, name); !nested) return nested;
      } else if (child.kind != YamlNode::Kind::scalar || child.quoted || !child.scalar.empty()) {
        const std::string got = child.kind == YamlNode::Kind::scalar ? "'" + child.scalar + "'"
                                                                      : std::string(yaml_kind_name(child.kind));
        return fail(at(file_, child.line, name + ": expected a section (keys indented below it), got " + got));
      }
    }
    return {};
  }

  // The line of the first of `keys` the file sets; 0 (no line) when it sets none of them.
  int line_of(const std::vector<std::string>& keys) const {
    for (const std::string& key : keys) {
      if (const auto found = lines_.find(key); found != lines_.end()) return found->second;
    }
    return 0;
  }

 private:
  const std::filesystem::path& file_;
  RunConfig& config_;
  std::map<std::string, int> lines_;
};

Result<std::string> read_text(const std::filesystem::path& file) {
  std::error_code ec;
  const auto status = std::filesystem::status(file, ec);
  if (status.type() == std::filesystem::file_type::not_found) {
    return fail(at(file, 0, "configuration file not found"));
  }
  if (!std::filesystem::is_regular_file(status)) return fail(at(file, 0, "not a regular file"));
  std::ifstream in(file, std::ios::binary);
  if (!in) return fail(at(file, 0, "cannot open for reading"));
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) return fail(at(file, 0, "read error"));
  return text.str();
}

void open_sections(std::string& out, std::vector<std::string>& open, const std::vector<std::string>& path) {
  std::size_t common = 0;
  while (common < open.size() && common < path.size() && open[common] == path[common]) ++common;
  open.resize(common);
  for (std::size_t level = common; level < path.size(); ++level) {
    if (level == 0) out += '\n';
    out += std::string(2 * level, ' ') + path[level] + ":\n";
    open.push_back(path[level]);
  }
}

}  // namespace

Result<RunConfig> load_run_config(const std::filesystem::path& file) {
  auto text = read_text(file);
  if (!text) return std::unexpected(text.error());
  auto root = parse_yaml_subset(*text, file);
  if (!root) return std::unexpected(root.error());

  RunConfig config;
  Loader loader(file, config);
  if (auto read = loader.section(*root, ""); !read) return std::unexpected(read.error());
  // Each key was range-checked as it was read; what is left is what no single key shows.
  if (auto problem = run_config_detail::cross_key_problem(config)) {
    return fail(at(file, loader.line_of(problem->keys), problem->message));
  }
  if (auto valid = validate_run_config(config); !valid) return fail(at(file, 0, valid.error().message));
  return config;
}

Result<void> validate_run_config(const RunConfig& config) {
  for (const KeySpec& spec : key_specs()) {
    if (auto problem = spec.check(config)) return fail(*problem);
  }
  if (auto problem = run_config_detail::cross_key_problem(config)) return fail(problem->message);
  // The simulated cell's scene shares its limits with `dartcatch sim`, except that the live cell
  // allows throws 0 (as many as the run holds) and up to 2000 fps, both checked above.
  sim::SceneConfig scene = config.sim.scene;
  scene.throws = std::max(scene.throws, 1);
  scene.fps = std::min(scene.fps, 1000.0);
  if (auto valid = validate_scene(scene); !valid) return fail("sim: " + valid.error().message);
  return {};
}

std::string format_run_config(const RunConfig& config) {
  std::string out = "# dartcatch run configuration (docs/configuration.md)\n";
  std::vector<std::string> open;
  for (const KeySpec& spec : key_specs()) {
    const auto value = spec.write(config);
    if (!value) continue;
    std::vector<std::string> path;
    std::string_view rest = spec.name;
    for (auto dot = rest.find('.'); dot != std::string_view::npos; dot = rest.find('.')) {
      path.emplace_back(rest.substr(0, dot));
      rest.remove_prefix(dot + 1);
    }
    open_sections(out, open, path);
    out += std::string(2 * path.size(), ' ') + std::string(rest) + ": " + *value + "\n";
  }
  return out;
}

std::vector<std::string> run_config_keys() {
  std::vector<std::string> names;
  for (const KeySpec& spec : key_specs()) names.push_back(spec.name);
  return names;
}

}  // namespace dartcatch::tools
