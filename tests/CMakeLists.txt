# suites mirror the source folders: models/x.cpp <-> tests/models/x_test.cpp. One test binary per
# folder, from every *_test.cpp in it.
foreach(dir models planner sim tools)
  file(GLOB suite_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*_test.cpp)
  if(suite_sources)
    set(libs uavsim_${dir})
    if(dir STREQUAL "tools")
      set(libs uavsim_cli lodepng::lodepng)
    elseif(dir STREQUAL "sim")
      list(APPEND libs lodepng::lodepng)  # tests write their own heightmaps
    endif()
    uavsim_add_test(${dir}_test SOURCES ${suite_sources} LIBS ${libs})
    if(dir STREQUAL "tools")
      add_dependencies(tools_test uavsim)  # runs the real executable
    endif()
  endif()
endforeach()
# suites with their own build rules
foreach(sub sim/render robustness)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()
