# sim/render: OSMesa (llvmpipe) frames and PNG sequences of a run directory.
# reads run directories with the simulator's own phase names (planner/mission.h).
# expects the parent to define lodepng::lodepng, Eigen3::Eigen, ZLIB::ZLIB, Threads::Threads and
# nlohmann_json::nlohmann_json; finds OSMesa and FreeType itself.
find_package(PkgConfig REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
pkg_check_modules(FREETYPE2 REQUIRED IMPORTED_TARGET freetype2)

add_library(uavsim_render STATIC
  run_data.cpp
  image.cpp
  frame_renderer.cpp
  render.cpp)
# headers are included as "sim/render/..." and "sim/palette.h" from the repository root
target_include_directories(uavsim_render PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/../..)
target_compile_features(uavsim_render PUBLIC cxx_std_20)
target_link_libraries(uavsim_render
  PUBLIC Eigen3::Eigen uavsim_planner uavsim_io
  PRIVATE lodepng::lodepng ZLIB::ZLIB Threads::Threads nlohmann_json::nlohmann_json
          PkgConfig::OSMESA PkgConfig::FREETYPE2)
