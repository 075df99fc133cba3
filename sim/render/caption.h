// sim/render/caption.h: the caption font (FreeType glyphs, ASCII only) and text composited on the
// CPU onto a finished frame.
#pragma once

#include <array>
#include <filesystem>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "sim/palette.h"
#include "sim/render/image.h"

namespace uavsim::render {

// Printable ASCII (32..126) rendered once at a pixel size; other characters are skipped.
// Not copyable.
class Font {
 public:
  // throws InputError naming the file if FreeType cannot load it, std::runtime_error if FreeType
  // does not start
  Font(const std::filesystem::path& path, int px);
  ~Font();
  Font(const Font&) = delete;
  Font& operator=(const Font&) = delete;

  int line_height() const { return line_h_; }
  int ascent() const { return ascent_; }
  // advance width of s in pixels
  int text_width(const std::string& s) const;
  // blends s onto img at pen position (x, baseline), clipped to the image
  void draw_text(Image& img, int x, int baseline, const std::string& s, Rgb8 col) const;

 private:
  struct Glyph {
    int w = 0, h = 0, left = 0, top = 0, advance = 0;
    std::vector<unsigned char> a;  // coverage, w*h
  };
  struct FreeType;  // FT_Library and FT_Face, kept out of this header
  std::unique_ptr<FreeType> ft_;
  std::array<Glyph, 128> glyphs_;
  int line_h_ = 0, ascent_ = 0;
};

// caption lines (text, colour) in a darkened box at the top left of img
void draw_caption_box(Image& img, const Font& font,
                      const std::vector<std::pair<std::string, Rgb8>>& lines);

}  // namespace uavsim::render
