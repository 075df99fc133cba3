# tools/examples: what a user copies. The C++ controller plugin is built with uavsim so the tests
# can load it (build/libuavsim_pursuit_plugin.so).
add_library(uavsim_pursuit_plugin MODULE cpp/pursuit_plugin.cpp)
target_link_libraries(uavsim_pursuit_plugin PRIVATE uavsim_planner)
set_target_properties(uavsim_pursuit_plugin PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
