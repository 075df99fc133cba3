// sim/render/image.cpp: fast PNG encoding (lodepng + zlib's deflate).
#include "sim/render/image.h"

#include <lodepng.h>
#include <zlib.h>

#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <thread>

namespace uavsim::render {
namespace {

// lodepng's own deflate is several times slower than zlib's; this hands the zlib stream to zlib.
// lodepng frees *out with free(), so it is allocated with malloc.
unsigned zlib_compress(unsigned char** out, size_t* outsize, const unsigned char* in, size_t insize,
                       const LodePNGCompressSettings* settings) {
  const int level = *static_cast<const int*>(settings->custom_context);
  uLongf n = compressBound(static_cast<uLong>(insize));
  auto* buf = static_cast<unsigned char*>(std::malloc(n));
  if (!buf) return 83;  // lodepng's "memory allocation failed"
  if (compress2(buf, &n, in, static_cast<uLong>(insize), level) != Z_OK) {
    std::free(buf);
    return 111;  // lodepng's generic "zlib error"
  }
  *out = buf;
  *outsize = n;
  return 0;
}

}  // namespace

std::vector<std::uint8_t> encode_png(const Image& img, int zlib_level) {
  lodepng::State state;
  state.info_raw.colortype = LCT_RGBA;
  state.info_raw.bitdepth = 8;
  state.info_png.color.colortype = LCT_RGBA;
  state.info_png.color.bitdepth = 8;
  // keep RGBA as is: auto_convert would scan every pixel for a smaller colour type
  state.encoder.auto_convert = 0;
  // the "up" filter for every row: trying all five filters per row costs more than it saves here
  state.encoder.filter_strategy = LFS_TWO;
  state.encoder.zlibsettings.custom_zlib = zlib_compress;
  state.encoder.zlibsettings.custom_context = &zlib_level;
  std::vector<std::uint8_t> out;
  unsigned err = lodepng::encode(out, img.rgba.data(), static_cast<unsigned>(img.width),
                                 static_cast<unsigned>(img.height), state);
  if (err) throw std::runtime_error(std::string("png encoding failed: ") + lodepng_error_text(err));
  return out;
}

}  // namespace uavsim::render
