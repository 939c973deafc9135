#include "recording/text_io.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <system_error>

namespace dartcatch::recording_detail {

std::string at(const std::filesystem::path& file, int line, std::string_view what) {
  std::string message = file.string();
  if (line > 0) {
    message += ':';
    message += std::to_string(line);
  }
  message += ": ";
  message += what;
  return message;
}

bool file_absent(const std::filesystem::path& file) {
  std::error_code ec;
  return std::filesystem::status(file, ec).type() == std::filesystem::file_type::not_found;
}

bool regular_file_exists(const std::filesystem::path& file) {
  std::error_code ec;
  return std::filesystem::is_regular_file(file, ec);
}

Result<std::string> read_file(const std::filesystem::path& file) {
  std::error_code ec;
  const auto status = std::filesystem::status(file, ec);
  if (status.type() == std::filesystem::file_type::not_found) return fail(at(file, 0, "file not found"));
  if (ec) return fail(at(file, 0, "cannot access: " + ec.message()));
  if (!std::filesystem::is_regular_file(status)) return fail(at(file, 0, "not a regular file"));
  std::FILE* f = std::fopen(file.c_str(), "rb");
  if (f == nullptr) return fail(at(file, 0, "cannot open for reading"));
  std::string bytes;
  char buffer[65536];
  std::size_t got = 0;
  while ((got = std::fread(buffer, 1, sizeof buffer, f)) > 0) bytes.append(buffer, got);
  const bool failed = std::ferror(f) != 0;
  std::fclose(f);
  if (failed) return fail(at(file, 0, "read error"));
  return bytes;
}

Result<void> write_file(const std::filesystem::path& file, std::string_view bytes) {
  std::filesystem::path temp = file;
  temp += ".partial";
  std::FILE* f = std::fopen(temp.c_str(), "wb");
  if (f == nullptr) return fail(at(file, 0, "cannot open for writing"));
  const bool wrote = std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size();
  const bool closed = std::fclose(f) == 0;
  std::error_code ec;
  if (!wrote || !closed) {
    std::filesystem::remove(temp, ec);
    return fail(at(file, 0, "write error"));
  }
  std::filesystem::rename(temp, file, ec);
  if (ec) {
    std::error_code ignored;
    std::filesystem::remove(temp, ignored);
    return fail(at(file, 0, "cannot rename into place: " + ec.message()));
  }
  return {};
}

namespace {
template <class T>
std::optional<T> parse_whole(std::string_view text) {
  if (text.empty()) return std::nullopt;
  T value{};
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (ec != std::errc{} || ptr != end) return std::nullopt;
  return value;
}
}  // namespace

std::optional<std::int64_t> parse_int64(std::string_view text) { return parse_whole<std::int64_t>(text); }
std::optional<int> parse_int(std::string_view text) { return parse_whole<int>(text); }

std::optional<double> parse_double(std::string_view text) {
  const auto value = parse_whole<double>(text);
  if (!value || !std::isfinite(*value)) return std::nullopt;
  return value;
}

std::string format_double(double value) {
  char buffer[32];
  const int n = std::snprintf(buffer, sizeof buffer, "%.17g", value);
  return std::string(buffer, n > 0 ? static_cast<std::size_t>(n) : 0);
}

std::string_view trim(std::string_view text) {
  const auto first = text.find_first_not_of(" \t\r\n");
  if (first == std::string_view::npos) return {};
  const auto last = text.find_last_not_of(" \t\r\n");
  return text.substr(first, last - first + 1);
}

}  // namespace dartcatch::recording_detail
