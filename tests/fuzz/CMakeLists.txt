# tests/fuzz: libFuzzer targets (configure with CC=clang CXX=clang++ -DUAVSIM_FUZZ=ON; see
# tools/fuzz). The top-level CMakeLists.txt instruments every library in this build, so each
# target links the library it exercises like any other tool does.
#   scene_fuzz      parse_scene (scene files)
#   run_dir_fuzz    parse_run and sample_at (a run directory's files: the replay path)
#   heightmap_fuzz  decode_heightmap_png (the simulator's and the renderer's one decoder)
foreach(target scene_fuzz run_dir_fuzz heightmap_fuzz)
  add_executable(${target} ${target}.cpp)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  set_target_properties(${target} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
endforeach()
target_link_libraries(scene_fuzz PRIVATE uavsim_scene)
target_link_libraries(run_dir_fuzz PRIVATE uavsim_scene)
target_link_libraries(heightmap_fuzz PRIVATE uavsim_scene)
