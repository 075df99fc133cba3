# tests for sim/render (added from tests/CMakeLists.txt when the renderer is built)
if(TARGET uavsim_render)
  add_library(uavsim_render_fixture STATIC fixture_run.cpp)
  target_include_directories(uavsim_render_fixture PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/../../..)
  target_link_libraries(uavsim_render_fixture PUBLIC Eigen3::Eigen PRIVATE lodepng::lodepng)
  uavsim_add_test(render_test
    SOURCES run_data_test.cpp render_test.cpp
    LIBS uavsim_render uavsim_render_fixture lodepng::lodepng)
endif()
