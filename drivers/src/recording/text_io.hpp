#pragma once
// File and number helpers shared by the recording readers and writers. Every failure comes
// back as an Error whose message starts with the file's path, so callers never re-word it.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

#include "dartcatch/drivers/error.hpp"

namespace dartcatch::recording_detail {

// "path:LINE: what" (or "path: what" when line is 0): the one message format of the module.
std::string at(const std::filesystem::path& file, int line, std::string_view what);

// True only when the file is known not to exist (an unreadable directory is not "absent").
bool file_absent(const std::filesystem::path& file);
bool regular_file_exists(const std::filesystem::path& file);
// Whole file as bytes; distinguishes "not found" from other failures.
Result<std::string> read_file(const std::filesystem::path& file);
// Writes via a temporary sibling and renames it, so a reader never sees half a file.
Result<void> write_file(const std::filesystem::path& file, std::string_view bytes);

// Whole-field parses (std::from_chars must consume every character). Non-finite doubles are
// rejected because no field of the format may hold them.
std::optional<std::int64_t> parse_int64(std::string_view text);
std::optional<int> parse_int(std::string_view text);
std::optional<double> parse_double(std::string_view text);

// Shortest text that reads back to the same double (%.17g).
std::string format_double(double value);

std::string_view trim(std::string_view text);

}  // namespace dartcatch::recording_detail
