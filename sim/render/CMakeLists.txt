# sim/render: OSMesa (llvmpipe) frames and PNG sequences of a run directory. Reads runs through
# sim/run_format.h (uavsim_scene), so it needs no Bullet. Expects the parent to define
# lodepng::lodepng, ZLIB::ZLIB, Threads::Threads; finds OSMesa and FreeType itself.
find_package(PkgConfig REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
pkg_check_modules(FREETYPE2 REQUIRED IMPORTED_TARGET freetype2)

add_library(uavsim_render STATIC
  camera.cpp
  caption.cpp
  colours.cpp
  frame_renderer.cpp
  gl_context.cpp
  image.cpp
  meshes.cpp
  render.cpp
  terrain.cpp
  view_math.cpp)
target_link_libraries(uavsim_render
  PUBLIC uavsim_scene
  PRIVATE lodepng::lodepng ZLIB::ZLIB Threads::Threads PkgConfig::OSMESA PkgConfig::FREETYPE2)
