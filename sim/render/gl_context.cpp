// sim/render/gl_context.cpp: OSMesa setup, teardown and read-back.
#include "sim/render/gl_context.h"

#include <algorithm>
#include <cstdint>
#include <stdexcept>

namespace uavsim::render {

GlContext::GlContext(int width, int height) : width_(width), height_(height) {
  fb_.assign(std::size_t(width_) * height_ * 4, 0);
  ctx_ = OSMesaCreateContextExt(OSMESA_RGBA, 24, 0, 0, nullptr);
  if (!ctx_) throw std::runtime_error("OSMesaCreateContextExt failed");
  make_current();
}

GlContext::~GlContext() {
  OSMesaMakeCurrent(ctx_, fb_.data(), GL_UNSIGNED_BYTE, width_, height_);
  if (list_base_) glDeleteLists(list_base_, list_count_);
  OSMesaDestroyContext(ctx_);
}

void GlContext::make_current() {
  if (!OSMesaMakeCurrent(ctx_, fb_.data(), GL_UNSIGNED_BYTE, width_, height_)) {
    throw std::runtime_error("OSMesaMakeCurrent failed");
  }
}

GLuint GlContext::alloc_lists(GLsizei n) {
  list_base_ = glGenLists(n);
  list_count_ = n;
  return list_base_;
}

void GlContext::read_image(Image& out) {
  glFinish();
  // flip to top-down rows; force opaque alpha
  out.width = width_;
  out.height = height_;
  out.rgba.resize(fb_.size());
  const std::size_t row = std::size_t(width_) * 4;
  for (int y = 0; y < height_; ++y) {
    const std::uint8_t* src = &fb_[std::size_t(height_ - 1 - y) * row];
    std::uint8_t* dst = &out.rgba[std::size_t(y) * row];
    std::copy(src, src + row, dst);
    for (std::size_t k = 3; k < row; k += 4) dst[k] = 255;
  }
}

}  // namespace uavsim::render
