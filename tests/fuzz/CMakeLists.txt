# tests/fuzz: libFuzzer targets (configure with CC=clang CXX=clang++ -DUAVSIM_FUZZ=ON; see
# tools/fuzz). The sources parse_scene needs are compiled into the target itself with the fuzzer
# and sanitizer instrumentation, rather than linking the uninstrumented libraries.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "UAVSIM_FUZZ needs clang (libFuzzer): configure with CC=clang CXX=clang++")
endif()
set(FUZZ_SCENE_SOURCES
  ${PROJECT_SOURCE_DIR}/models/airframe.cpp
  ${PROJECT_SOURCE_DIR}/models/demand.cpp
  ${PROJECT_SOURCE_DIR}/models/model.cpp
  ${PROJECT_SOURCE_DIR}/models/kinematics.cpp
  ${PROJECT_SOURCE_DIR}/models/pointmass.cpp
  ${PROJECT_SOURCE_DIR}/planner/apf_planner.cpp
  ${PROJECT_SOURCE_DIR}/planner/controller.cpp
  ${PROJECT_SOURCE_DIR}/planner/guidance.cpp
  ${PROJECT_SOURCE_DIR}/planner/formation.cpp
  ${PROJECT_SOURCE_DIR}/planner/geometry.cpp
  ${PROJECT_SOURCE_DIR}/planner/mission.cpp
  ${PROJECT_SOURCE_DIR}/planner/priority.cpp
  ${PROJECT_SOURCE_DIR}/sim/heightmap.cpp
  ${PROJECT_SOURCE_DIR}/sim/scene.cpp)
add_executable(scene_fuzz scene_fuzz.cpp ${FUZZ_SCENE_SOURCES})
target_include_directories(scene_fuzz PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(scene_fuzz PRIVATE Eigen3::Eigen nlohmann_json::nlohmann_json lodepng::lodepng)
set(FUZZ_FLAGS -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g)
target_compile_options(scene_fuzz PRIVATE ${FUZZ_FLAGS})
target_link_options(scene_fuzz PRIVATE ${FUZZ_FLAGS})
set_target_properties(scene_fuzz PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
