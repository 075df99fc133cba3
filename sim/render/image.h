// sim/render/image.h: an 8-bit RGBA frame and its PNG encoding.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string_view>
#include <vector>

#include "sim/atomic_file.h"

namespace uavsim::render {

// width x height pixels, 4 bytes each (r, g, b, a), rows top to bottom
struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgba;
  const std::uint8_t* px(int x, int y) const { return &rgba[4 * (std::size_t(y) * width + x)]; }
};

// PNG bytes (8-bit RGBA, no colour-type conversion) using zlib's compress2 at zlib_level (1..9);
// throws std::runtime_error if lodepng fails.
std::vector<std::uint8_t> encode_png(const Image& img, int zlib_level = 2);

// writes bytes atomically (sim/atomic_file.h), so a reader or an interrupted render never sees a
// partial file. throws std::runtime_error.
inline void write_file_atomic(const std::filesystem::path& path,
                              const std::vector<std::uint8_t>& bytes) {
  uavsim::write_file_atomic(
      path, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

}  // namespace uavsim::render
