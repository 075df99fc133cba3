// sim/render/caption.cpp: FreeType glyphs and text blending.
#include "sim/render/caption.h"

#include <ft2build.h>

#include <algorithm>
#include <cstdint>
#include <stdexcept>
#include FT_FREETYPE_H

#include "sim/errors.h"

namespace uavsim::render {
namespace {

// darkens the pixels of x0..x1 x y0..y1 (clipped) to 40 %
void shade_box(Image& img, int x0, int y0, int x1, int y1) {
  x0 = std::max(0, x0), y0 = std::max(0, y0);
  x1 = std::min(img.width, x1), y1 = std::min(img.height, y1);
  for (int y = y0; y < y1; ++y) {
    for (int x = x0; x < x1; ++x) {
      std::uint8_t* p = &img.rgba[4 * (std::size_t(y) * img.width + x)];
      for (int k = 0; k < 3; ++k) p[k] = static_cast<std::uint8_t>(p[k] * 2 / 5);
    }
  }
}

}  // namespace

struct Font::FreeType {
  FT_Library lib = nullptr;
  FT_Face face = nullptr;
  ~FreeType() {
    if (face) FT_Done_Face(face);
    if (lib) FT_Done_FreeType(lib);
  }
};

Font::Font(const std::filesystem::path& path, int px) : ft_(std::make_unique<FreeType>()) {
  if (FT_Init_FreeType(&ft_->lib)) throw std::runtime_error("FreeType initialisation failed");
  if (FT_New_Face(ft_->lib, path.c_str(), 0, &ft_->face)) {
    throw InputError(path.string() + ": cannot load font (FreeType)");
  }
  const FT_Face face = ft_->face;
  FT_Set_Pixel_Sizes(face, 0, static_cast<FT_UInt>(px));
  ascent_ = static_cast<int>(face->size->metrics.ascender >> 6);
  line_h_ = static_cast<int>(face->size->metrics.height >> 6);
  for (int c = 32; c < 127; ++c) {
    if (FT_Load_Char(face, static_cast<FT_ULong>(c), FT_LOAD_RENDER)) continue;
    const FT_GlyphSlot g = face->glyph;
    Glyph& gl = glyphs_[c];
    gl.w = static_cast<int>(g->bitmap.width);
    gl.h = static_cast<int>(g->bitmap.rows);
    gl.left = g->bitmap_left;
    gl.top = g->bitmap_top;
    gl.advance = static_cast<int>(g->advance.x >> 6);
    gl.a.resize(std::size_t(gl.w) * gl.h);
    for (int y = 0; y < gl.h; ++y) {
      for (int x = 0; x < gl.w; ++x) gl.a[y * gl.w + x] = g->bitmap.buffer[y * g->bitmap.pitch + x];
    }
  }
}

Font::~Font() = default;

int Font::text_width(const std::string& s) const {
  int w = 0;
  for (unsigned char c : s) w += c < 128 ? glyphs_[c].advance : 0;
  return w;
}

void Font::draw_text(Image& img, int x, int baseline, const std::string& s, Rgb8 col) const {
  for (unsigned char ch : s) {
    if (ch >= 128) continue;
    const Glyph& g = glyphs_[ch];
    for (int gy = 0; gy < g.h; ++gy) {
      const int y = baseline - g.top + gy;
      if (y < 0 || y >= img.height) continue;
      for (int gx = 0; gx < g.w; ++gx) {
        const int xx = x + g.left + gx;
        const unsigned a = g.a[gy * g.w + gx];
        if (xx < 0 || xx >= img.width || a == 0) continue;
        std::uint8_t* p = &img.rgba[4 * (std::size_t(y) * img.width + xx)];
        p[0] = static_cast<std::uint8_t>((col.r * a + p[0] * (255 - a)) / 255);
        p[1] = static_cast<std::uint8_t>((col.g * a + p[1] * (255 - a)) / 255);
        p[2] = static_cast<std::uint8_t>((col.b * a + p[2] * (255 - a)) / 255);
      }
    }
    x += g.advance;
  }
}

void draw_caption_box(Image& img, const Font& font,
                      const std::vector<std::pair<std::string, Rgb8>>& lines) {
  const int line_h = font.line_height();
  const int pad = std::max(3, line_h / 4);
  int w = 0;
  for (const auto& l : lines) w = std::max(w, font.text_width(l.first));
  shade_box(img, 0, 0, w + 2 * pad, int(lines.size()) * line_h + 2 * pad);
  for (std::size_t k = 0; k < lines.size(); ++k) {
    font.draw_text(img, pad, pad + font.ascent() + int(k) * line_h, lines[k].first,
                   lines[k].second);
  }
}

}  // namespace uavsim::render
