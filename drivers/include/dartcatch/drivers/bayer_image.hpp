#pragma once
// Raw BayerRG8 mosaics. The mosaic phase is always the full sensor's: sensor pixel (0,0) is R,
// so a window's pixel (i,j) sits at sensor (offset_x+i, offset_y+j). Offsets are even, which
// keeps the window's own (0,0) an R pixel.
#include <cstddef>
#include <cstdint>
#include <vector>

namespace dartcatch {

// Non-owning view of a mosaic window; what the detector consumes (from a file, a shm slot or
// a camera buffer alike).
struct BayerView {
  const std::uint8_t* data = nullptr;
  int width = 0;
  int height = 0;
  std::ptrdiff_t stride = 0;  // bytes between rows
  int offset_x = 0;           // window origin on the sensor (even)
  int offset_y = 0;

  const std::uint8_t* row(int y) const { return data + static_cast<std::ptrdiff_t>(y) * stride; }
  std::uint8_t at(int x, int y) const { return row(y)[x]; }
};

// Owning mosaic for non-real-time code (simulator, recordings, tests).
struct BayerImage {
  int width = 0;
  int height = 0;
  int offset_x = 0;
  int offset_y = 0;
  std::vector<std::uint8_t> pixels;  // row-major, stride == width

  BayerImage() = default;
  BayerImage(int w, int h, int ox = 0, int oy = 0)
      : width(w), height(h), offset_x(ox), offset_y(oy),
        pixels(static_cast<std::size_t>(w) * static_cast<std::size_t>(h), 0) {}

  std::uint8_t& at(int x, int y) { return pixels[static_cast<std::size_t>(y) * width + x]; }
  std::uint8_t at(int x, int y) const { return pixels[static_cast<std::size_t>(y) * width + x]; }
  BayerView view() const { return {pixels.data(), width, height, width, offset_x, offset_y}; }
};

}  // namespace dartcatch
