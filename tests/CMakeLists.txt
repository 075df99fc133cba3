# a synthetic run directory written from analytic paths (render, run-format tests; render bench)
add_library(uavsim_run_fixture STATIC sim/fixture_run.cpp)
target_include_directories(uavsim_run_fixture PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(uavsim_run_fixture PUBLIC Eigen3::Eigen PRIVATE lodepng::lodepng)

# a controller plugin that misbehaves on purpose (tests/tools/plugin_cli_test.cpp)
add_library(uavsim_bad_plugin MODULE tools/bad_plugin.cpp)
target_link_libraries(uavsim_bad_plugin PRIVATE uavsim_planner)
set_target_properties(uavsim_bad_plugin PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
# and two the loader must refuse: built for another plugin interface, or before there were any
add_library(uavsim_abi_future_plugin MODULE tools/abi_plugin.cpp)
target_compile_definitions(uavsim_abi_future_plugin PRIVATE ABI_VERSION=999)
add_library(uavsim_abi_none_plugin MODULE tools/abi_plugin.cpp)
set_target_properties(uavsim_abi_future_plugin uavsim_abi_none_plugin PROPERTIES
                      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)

# suites mirror the source folders: models/x.cpp <-> tests/models/x_test.cpp. One test binary per
# folder, from every *_test.cpp in it.
foreach(dir models planner sim tools)
  file(GLOB suite_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*_test.cpp)
  list(FILTER suite_sources EXCLUDE REGEX "fixture_run")
  if(suite_sources)
    set(libs uavsim_${dir})
    if(dir STREQUAL "tools")
      set(libs uavsim_cli lodepng::lodepng)  # view_pack, run_format
    elseif(dir STREQUAL "sim")
      list(APPEND libs uavsim_run_fixture lodepng::lodepng)  # tests write their own heightmaps
    endif()
    uavsim_add_test(${dir}_test SOURCES ${suite_sources} LIBS ${libs})
    if(dir STREQUAL "tools")
      add_dependencies(tools_test uavsim uavsim_pursuit_plugin uavsim_bad_plugin  # the real binary
                       uavsim_abi_future_plugin uavsim_abi_none_plugin)
      # the page tests need the viewer's bundle, which a build without UAVSIM_VIEWER (the
      # sanitizer build) does not make: they skip there, saying so
      target_compile_definitions(tools_test PRIVATE UAVSIM_VIEWER_BUILT=$<BOOL:${UAVSIM_VIEWER}>)
    endif()
  endif()
endforeach()
# suites with their own build rules
if(UAVSIM_RENDER)
  add_subdirectory(sim/render)
endif()
add_subdirectory(robustness)
add_subdirectory(faults)

# the replay viewer in headless Chromium (tools/viewer/test): a real run and its page first
if(UAVSIM_VIEWER)
  add_test(NAME ViewerPage
    COMMAND sh -c "rm -rf '${UAVSIM_VIEWER_TEST_RUN}' && '${CMAKE_BINARY_DIR}/uavsim' run '${PROJECT_SOURCE_DIR}/scenes/paper_fig7.json' -q --out '${UAVSIM_VIEWER_TEST_RUN}' > /dev/null && '${CMAKE_BINARY_DIR}/uavsim' view '${UAVSIM_VIEWER_TEST_RUN}' -q --out '${UAVSIM_VIEWER_TEST_HTML}'")
  set_tests_properties(ViewerPage PROPERTIES FIXTURES_SETUP uavsim_viewer_page LABELS "viewer")
endif()
