#pragma once
// DIR/recording.yaml: the format marker, the version and the camera list.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "dartcatch/drivers/error.hpp"

namespace dartcatch::recording_detail {

struct Manifest {
  int version = 0;
  std::int64_t exposure_ns = 0;
  std::vector<std::string> cameras;
};

Result<Manifest> read_manifest(const std::filesystem::path& file);
std::string manifest_text(const Manifest& manifest);

// Empty when the names are a valid camera list (non-empty, unique, [A-Za-z0-9_-]+).
std::optional<std::string> camera_names_problem(const std::vector<std::string>& names);

}  // namespace dartcatch::recording_detail
