// sim/render/gl_context.h: one OSMesa (llvmpipe) context drawing into a colour buffer it owns.
#pragma once

#include <GL/gl.h>
#include <GL/osmesa.h>

#include <vector>

#include "sim/render/image.h"

namespace uavsim::render {

// An RGBA OSMesa context with a 24-bit depth buffer and a width x height colour buffer. Every
// GL call must happen on a thread where make_current() was called last. Not copyable.
class GlContext {
 public:
  // creates the context and makes it current; std::runtime_error if OSMesa fails
  GlContext(int width, int height);
  // makes the context current, deletes the display lists of alloc_lists() and destroys it
  ~GlContext();
  GlContext(const GlContext&) = delete;
  GlContext& operator=(const GlContext&) = delete;

  // std::runtime_error if OSMesa refuses
  void make_current();

  // n consecutive display list names, deleted with the context; call once
  GLuint alloc_lists(GLsizei n);

  // waits for GL to finish and copies the colour buffer to out, rows top to bottom, alpha 255
  // (blending writes into the alpha channel)
  void read_image(Image& out);

 private:
  int width_, height_;
  OSMesaContext ctx_ = nullptr;
  std::vector<unsigned char> fb_;  // OSMesa's colour buffer, bottom row first
  GLuint list_base_ = 0;
  GLsizei list_count_ = 0;
};

}  // namespace uavsim::render
