#include "sim/heightmap.h"

#include <lodepng.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "sim/errors.h"
#include "sim/input_file.h"

namespace uavsim {

bool Heightmap::contains(double x, double y) const {
  return x >= origin_m.x() && x <= origin_m.x() + size_m.x() && y >= origin_m.y() &&
         y <= origin_m.y() + size_m.y();
}

double Heightmap::height_at(double x, double y) const {
  if (!contains(x, y)) return std::numeric_limits<double>::quiet_NaN();
  const double gx = (x - origin_m.x()) / dx(), gy = (y - origin_m.y()) / dy();
  const int ix = std::clamp(static_cast<int>(std::floor(gx)), 0, nx - 2);
  const int iy = std::clamp(static_cast<int>(std::floor(gy)), 0, ny - 2);
  const double u = gx - ix, v = gy - iy;
  const double h00 = at(ix, iy), h10 = at(ix + 1, iy), h01 = at(ix, iy + 1),
               h11 = at(ix + 1, iy + 1);
  if (u + v <= 1.0) return h00 + u * (h10 - h00) + v * (h01 - h00);
  return h11 + (1.0 - u) * (h01 - h11) + (1.0 - v) * (h10 - h11);
}

double Heightmap::max_height() const {
  return z_m.empty() ? height_min_m : *std::max_element(z_m.begin(), z_m.end());
}

namespace {

// a PNG's signature (8 bytes) and IHDR chunk (4 length + 4 type + 13 data + 4 CRC)
constexpr std::size_t kPngHeaderBytes = 33;

void check_size(const std::string& name, unsigned w, unsigned h, int max_side) {
  if (w < 2 || h < 2)
    throw InputError(name + ": heightmap is " + std::to_string(w) + "x" + std::to_string(h) +
                     " pixels; at least 2x2 are needed");
  if (w > static_cast<unsigned>(max_side) || h > static_cast<unsigned>(max_side))
    throw InputError(name + ": heightmap is " + std::to_string(w) + "x" + std::to_string(h) +
                     " pixels; at most " + std::to_string(max_side) + " on a side are accepted");
}

// width and height from the header, or InputError naming `name`
void inspect(const std::string& name, const unsigned char* data, std::size_t size, unsigned& w,
             unsigned& h, LodePNGColorType& type, unsigned& bitdepth) {
  lodepng::State st;
  if (unsigned err = lodepng_inspect(&w, &h, &st, data, size))
    throw InputError(name + ": not a valid PNG: " + lodepng_error_text(err));
  type = st.info_png.color.colortype;
  bitdepth = st.info_png.color.bitdepth;
}

}  // namespace

Heightmap decode_heightmap_png(std::string_view bytes, const std::string& name,
                               const Eigen::Vector2d& origin_m, const Eigen::Vector2d& size_m,
                               double hmin, double hmax, int max_side) {
  const auto* data = reinterpret_cast<const unsigned char*>(bytes.data());
  unsigned w = 0, h = 0;
  LodePNGColorType type = LCT_GREY;
  unsigned bitdepth = 8;
  // the header first: a huge image is refused before it is decoded
  inspect(name, data, bytes.size(), w, h, type, bitdepth);
  check_size(name, w, h, max_side);
  // grey images decode to grey (lodepng converts grey to 8-bit grey, or 16-bit grey to itself),
  // anything else to 16-bit RGBA, which lodepng can convert every PNG type to (palette included;
  // its grey conversion refuses palettes), and then every pixel must be grey. Either way a pixel
  // becomes the same 16-bit value (an 8-bit g is g * 257, as lodepng's RGBA16 gives it).
  struct Layout {
    LodePNGColorType type;
    unsigned bits;
    int channels;
  };
  const Layout lay = !(type == LCT_GREY || type == LCT_GREY_ALPHA) ? Layout{LCT_RGBA, 16, 4}
                     : bitdepth == 16 ? Layout{type, 16, type == LCT_GREY ? 1 : 2}
                                      : Layout{LCT_GREY, 8, 1};
  std::vector<unsigned char> img;
  if (unsigned err = lodepng::decode(img, w, h, data, bytes.size(), lay.type, lay.bits))
    throw InputError(name + ": not a valid PNG: " + lodepng_error_text(err));
  auto channel = [&](std::size_t px, int c) -> unsigned {
    const std::size_t i = static_cast<std::size_t>(lay.channels) * px + static_cast<std::size_t>(c);
    if (lay.bits == 8) return img[i] * 257u;
    return (static_cast<unsigned>(img[2 * i]) << 8) | img[2 * i + 1];  // big-endian samples
  };
  if (lay.type == LCT_RGBA) {
    for (std::size_t px = 0; px < static_cast<std::size_t>(w) * h; ++px) {
      if (channel(px, 0) != channel(px, 1) || channel(px, 0) != channel(px, 2))
        throw InputError(name + ": pixel (" + std::to_string(px % w) + ", " +
                         std::to_string(px / w) + ") is coloured; a heightmap must be grayscale");
    }
  }
  Heightmap hm;
  hm.nx = static_cast<int>(w);
  hm.ny = static_cast<int>(h);
  hm.origin_m = origin_m;
  hm.size_m = size_m;
  hm.height_min_m = hmin;
  hm.height_max_m = hmax;
  hm.z_m.resize(static_cast<std::size_t>(w) * h);
  for (unsigned row = 0; row < h; ++row) {
    const unsigned iy = h - 1 - row;  // image row 0 is the north edge
    for (unsigned ix = 0; ix < w; ++ix) {
      const unsigned v = channel(static_cast<std::size_t>(row) * w + ix, 0);
      hm.z_m[static_cast<std::size_t>(iy) * w + ix] = hmin + (hmax - hmin) * (v / 65535.0);
    }
  }
  return hm;
}

std::uintmax_t max_heightmap_file_bytes(int max_side) {
  // the largest PNG a max_side x max_side image needs: 16-bit RGBA stored uncompressed (deflate's
  // stored blocks add 5 bytes in 65535), a filter byte per row, room for ancillary chunks
  const auto side = static_cast<std::uintmax_t>(max_side);
  const std::uintmax_t raw = side * (side * 8 + 1);
  return raw + raw / 8192 + (1u << 20);
}

Heightmap load_heightmap_png(const std::filesystem::path& file, const Eigen::Vector2d& origin_m,
                             const Eigen::Vector2d& size_m, double hmin, double hmax,
                             int max_side) {
  const std::string name = file.string();
  // the header before the whole file (streamed: a huge or bogus file costs 33 bytes)
  {
    std::uintmax_t size = 0;
    const std::string head = read_input_prefix(file, kPngHeaderBytes, &size);
    unsigned w = 0, h = 0;
    LodePNGColorType type = LCT_GREY;
    unsigned bitdepth = 8;
    inspect(name, reinterpret_cast<const unsigned char*>(head.data()), head.size(), w, h, type,
            bitdepth);
    check_size(name, w, h, max_side);
  }
  const std::string bytes =
      read_input_file(file, max_heightmap_file_bytes(max_side),
                      "more than a " + std::to_string(max_side) + "x" + std::to_string(max_side) +
                          " PNG heightmap needs",
                      "no such file (a PNG heightmap is expected)");
  return decode_heightmap_png(bytes, name, origin_m, size_m, hmin, hmax, max_side);
}

}  // namespace uavsim
