# tests/fuzz: libFuzzer targets (configure with CC=clang CXX=clang++ -DUAVSIM_FUZZ=ON; see
# tools/fuzz). The top-level CMakeLists.txt instruments every library in this build, so the target
# links uavsim_scene like any other tool does.
add_executable(scene_fuzz scene_fuzz.cpp)
target_link_libraries(scene_fuzz PRIVATE uavsim_scene)
target_link_options(scene_fuzz PRIVATE -fsanitize=fuzzer)
set_target_properties(scene_fuzz PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
