# sim/: two libraries, so the renderer and tools that read run directories need no Bullet.
#   uavsim_scene  scene files, heightmaps, the run directory format (sim/run_format.h), metrics
#   uavsim_sim    the Bullet world, the tick loop, recorders, sweeps
add_library(uavsim_scene
  atomic_file.cpp
  cpu_check.cpp
  expect.cpp
  heightmap.cpp
  input_file.cpp
  metrics.cpp
  run_format.cpp
  run_format_h5.cpp
  scene.cpp
  scene_json.cpp)
target_include_directories(uavsim_scene PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(uavsim_scene PUBLIC uavsim_planner nlohmann_json::nlohmann_json
                                   PRIVATE lodepng::lodepng hdf5::hdf5)
# the CPU question runs before anything compiled for AVX2 does (sim/cpu_check.h)
if(UAVSIM_AVX2_ACTIVE)
  set_source_files_properties(cpu_check.cpp PROPERTIES
    COMPILE_OPTIONS "-mno-avx" COMPILE_DEFINITIONS UAVSIM_BUILT_FOR_AVX2)
endif()
add_library(uavsim_sim
  check.cpp
  recorder.cpp
  runner.cpp
  sim.cpp
  spatial_grid.cpp
  stages.cpp
  study.cpp
  sweep.cpp
  sweep_wire.cpp
  world.cpp)
target_link_libraries(uavsim_sim PUBLIC uavsim_scene PkgConfig::BULLET Threads::Threads)
