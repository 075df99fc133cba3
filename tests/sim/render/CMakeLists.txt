# tests for sim/render (added from tests/CMakeLists.txt when the renderer is built)
uavsim_add_test(render_test
  SOURCES render_options_test.cpp render_test.cpp
  LIBS uavsim_render uavsim_run_fixture lodepng::lodepng)
