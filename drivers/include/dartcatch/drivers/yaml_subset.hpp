#pragma once
// A parser for the small YAML subset that recording.yaml, OpenCV FileStorage files and the
// run configuration (docs/configuration.md) use:
// block mappings by indentation, `key: value` scalars (plain or quoted), tags (`!!opencv-matrix`),
// flow sequences of scalars (`[a, b]`, may span lines), block sequences of scalars (`- a`),
// comments, an optional `%YAML:1.0` / `%YAML 1.0` directive and `---`. Anything else (anchors,
// flow mappings, block scalars, nested sequences) is refused with its line number rather than
// misread.
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "dartcatch/drivers/error.hpp"

namespace dartcatch {

struct YamlNode {
  enum class Kind { scalar, sequence, mapping };
  Kind kind = Kind::scalar;
  int line = 0;             // where the node (or its key) starts
  std::string key;          // set when the node is a mapping entry
  std::string tag;          // without the leading "!!" / "!", empty when untagged
  std::string scalar;       // value of a scalar (unquoted, escapes resolved)
  bool quoted = false;
  std::vector<YamlNode> children;  // sequence items, or mapping entries in file order

  const YamlNode* find(std::string_view name) const;
};

// Parses TEXT (the contents of FILE; FILE only names it in messages). The document is a mapping.
Result<YamlNode> parse_yaml_subset(std::string_view text, const std::filesystem::path& file);

// "a scalar", "a sequence", "a mapping" (for messages).
const char* yaml_kind_name(YamlNode::Kind kind);

}  // namespace dartcatch
