#include "recording/manifest.hpp"

#include "dartcatch/drivers/recording.hpp"
#include "dartcatch/drivers/yaml_subset.hpp"
#include "recording/text_io.hpp"

namespace dartcatch::recording_detail {

namespace {

constexpr std::string_view kFormatName = "dartcatch-recording";

bool valid_camera_name(std::string_view name) {
  if (name.empty()) return false;
  for (const char c : name) {
    const bool ok = (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '-';
    if (!ok) return false;
  }
  return true;
}

}  // namespace

std::optional<std::string> camera_names_problem(const std::vector<std::string>& names) {
  if (names.empty()) return std::string("no cameras");
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (!valid_camera_name(names[i])) return "bad camera name '" + names[i] + "' (allowed: A-Z a-z 0-9 _ -)";
    for (std::size_t j = 0; j < i; ++j) {
      if (names[j] == names[i]) return "camera name '" + names[i] + "' appears twice";
    }
  }
  return std::nullopt;
}

Result<Manifest> read_manifest(const std::filesystem::path& file) {
  auto text = read_file(file);
  if (!text) return std::unexpected(text.error());
  auto root = parse_yaml_subset(*text, file);
  if (!root) return std::unexpected(root.error());

  const YamlNode* format = root->find("format");
  if (format == nullptr) return fail(at(file, root->line, "missing key 'format' (expected 'format: dartcatch-recording')"));
  if (format->kind != YamlNode::Kind::scalar || format->scalar != kFormatName) {
    return fail(at(file, format->line, "format is '" + format->scalar + "', expected '" + std::string(kFormatName) + "'"));
  }

  Manifest manifest;
  const YamlNode* version = root->find("version");
  if (version == nullptr) return fail(at(file, root->line, "missing key 'version'"));
  const auto number = version->kind == YamlNode::Kind::scalar ? parse_int(version->scalar) : std::nullopt;
  if (!number) return fail(at(file, version->line, "version '" + version->scalar + "' is not an integer"));
  if (*number < 1) return fail(at(file, version->line, "bad version " + std::to_string(*number)));
  if (*number > kRecordingFormatVersion) {
    return fail(at(file, version->line,
                   "the recording is version " + std::to_string(*number) + " and this build reads up to " +
                       std::to_string(kRecordingFormatVersion)));
  }
  manifest.version = *number;

  if (const YamlNode* exposure = root->find("exposure_ns")) {
    const auto ns = exposure->kind == YamlNode::Kind::scalar ? parse_int64(exposure->scalar) : std::nullopt;
    if (!ns || *ns < 0) {
      return fail(at(file, exposure->line, "exposure_ns '" + exposure->scalar + "' is not a non-negative integer"));
    }
    manifest.exposure_ns = *ns;
  }

  const YamlNode* cameras = root->find("cameras");
  if (cameras == nullptr) return fail(at(file, root->line, "missing key 'cameras'"));
  if (cameras->kind != YamlNode::Kind::sequence) {
    return fail(at(file, cameras->line, "cameras must be a list like [cam0, cam1]"));
  }
  for (const YamlNode& item : cameras->children) manifest.cameras.push_back(item.scalar);
  if (auto problem = camera_names_problem(manifest.cameras)) return fail(at(file, cameras->line, *problem));
  return manifest;
}

std::string manifest_text(const Manifest& manifest) {
  std::string out = "format: dartcatch-recording\nversion: " + std::to_string(manifest.version) + "\ncameras: [";
  for (std::size_t i = 0; i < manifest.cameras.size(); ++i) {
    if (i > 0) out += ", ";
    out += manifest.cameras[i];
  }
  out += "]\n";
  if (manifest.exposure_ns != 0) out += "exposure_ns: " + std::to_string(manifest.exposure_ns) + "\n";
  return out;
}

}  // namespace dartcatch::recording_detail
