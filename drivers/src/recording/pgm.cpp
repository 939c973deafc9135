// Binary PGM (P5, maxval 255): the container of one raw BayerRG8 mosaic.
#include <charconv>
#include <cstdio>
#include <string>

#include "dartcatch/drivers/recording.hpp"
#include "recording/text_io.hpp"

namespace dartcatch {

namespace {

using recording_detail::at;

// Larger than any sensor we will meet; keeps width*height far from overflow and refuses
// absurd headers before allocating.
constexpr int kMaxPgmSide = 1 << 16;

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f'; }

// Header whitespace may carry '#' comments (netpbm allows them between tokens).
void skip_space_and_comments(const std::string& bytes, std::size_t& pos) {
  while (pos < bytes.size()) {
    if (is_space(bytes[pos])) {
      ++pos;
    } else if (bytes[pos] == '#') {
      while (pos < bytes.size() && bytes[pos] != '\n') ++pos;
    } else {
      return;
    }
  }
}

Result<int> header_number(const std::string& bytes, std::size_t& pos, const std::filesystem::path& file,
                          const char* what) {
  skip_space_and_comments(bytes, pos);
  const char* begin = bytes.data() + pos;
  const char* end = bytes.data() + bytes.size();
  int value = 0;
  const auto [ptr, ec] = std::from_chars(begin, end, value);
  if (ec != std::errc{} || ptr == begin || (ptr != end && !is_space(*ptr) && *ptr != '#')) {
    return fail(at(file, 0, std::string("PGM header: bad ") + what));
  }
  pos = static_cast<std::size_t>(ptr - bytes.data());
  return value;
}

Result<BayerImage> read_pgm_unguarded(const std::filesystem::path& file) {
  auto read = recording_detail::read_file(file);
  if (!read) return std::unexpected(read.error());
  const std::string& bytes = *read;
  if (bytes.size() < 2 || bytes[0] != 'P' || bytes[1] != '5') {
    const std::string magic = bytes.substr(0, 2);
    return fail(at(file, 0, "not a binary PGM: magic '" + magic + "', expected 'P5'"));
  }
  std::size_t pos = 2;
  if (pos >= bytes.size() || !is_space(bytes[pos])) return fail(at(file, 0, "not a binary PGM: bad magic"));
  auto width = header_number(bytes, pos, file, "width");
  if (!width) return std::unexpected(width.error());
  auto height = header_number(bytes, pos, file, "height");
  if (!height) return std::unexpected(height.error());
  auto maxval = header_number(bytes, pos, file, "maxval");
  if (!maxval) return std::unexpected(maxval.error());
  if (*width <= 0 || *height <= 0 || *width > kMaxPgmSide || *height > kMaxPgmSide) {
    return fail(at(file, 0, "PGM size " + std::to_string(*width) + "x" + std::to_string(*height) + " out of range"));
  }
  if (*maxval != 255) return fail(at(file, 0, "PGM maxval " + std::to_string(*maxval) + ", expected 255"));
  // Exactly one whitespace character separates the header from the pixels.
  if (pos >= bytes.size() || !is_space(bytes[pos])) return fail(at(file, 0, "PGM header not terminated"));
  ++pos;
  const std::size_t expected = static_cast<std::size_t>(*width) * static_cast<std::size_t>(*height);
  const std::size_t present = bytes.size() - pos;
  if (present < expected) {
    return fail(at(file, 0, "truncated pixel data: " + std::to_string(present) + " bytes, expected " +
                                std::to_string(expected)));
  }
  if (present > expected) {
    return fail(at(file, 0, std::to_string(present - expected) + " bytes of trailing data after the pixels"));
  }
  BayerImage image(*width, *height);
  for (std::size_t i = 0; i < expected; ++i) image.pixels[i] = static_cast<std::uint8_t>(bytes[pos + i]);
  return image;
}

Result<void> write_pgm_unguarded(const std::filesystem::path& file, const BayerImage& image) {
  if (image.width <= 0 || image.height <= 0 || image.width > kMaxPgmSide || image.height > kMaxPgmSide) {
    return fail(at(file, 0, "cannot write an image of size " + std::to_string(image.width) + "x" +
                                std::to_string(image.height)));
  }
  const std::size_t count = static_cast<std::size_t>(image.width) * static_cast<std::size_t>(image.height);
  if (image.pixels.size() != count) {
    return fail(at(file, 0, "image holds " + std::to_string(image.pixels.size()) + " pixels, expected " +
                                std::to_string(count)));
  }
  std::string bytes = "P5\n" + std::to_string(image.width) + " " + std::to_string(image.height) + "\n255\n";
  bytes.append(reinterpret_cast<const char*>(image.pixels.data()), count);
  return recording_detail::write_file(file, bytes);
}

}  // namespace

Result<BayerImage> read_pgm(const std::filesystem::path& file) {
  try {
    return read_pgm_unguarded(file);
  } catch (const std::exception& e) {
    return fail(at(file, 0, std::string("unexpected failure: ") + e.what()));
  }
}

Result<void> write_pgm(const std::filesystem::path& file, const BayerImage& image) {
  try {
    return write_pgm_unguarded(file, image);
  } catch (const std::exception& e) {
    return fail(at(file, 0, std::string("unexpected failure: ") + e.what()));
  }
}

}  // namespace dartcatch
