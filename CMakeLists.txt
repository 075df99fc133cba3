cmake_minimum_required(VERSION 3.20)
project(uavsim VERSION 0.1.0 LANGUAGES C CXX)

# one place for build options (MuJoCo cmake/MujocoOptions.cmake, Box2D CMakeLists.txt)
option(UAVSIM_WERROR "treat compiler warnings as errors" OFF)
option(UAVSIM_SANITIZE "build with AddressSanitizer + UBSan" OFF)
option(UAVSIM_FUZZ "build the libFuzzer targets (needs clang)" OFF)
option(UAVSIM_RENDER "build the OSMesa renderer (sim/render)" ON)
option(UAVSIM_BENCH "build the Google Benchmark suite (tools/bench)" ON)
option(UAVSIM_VIEWER "bundle the 3-D replay viewer (tools/viewer; needs node and npm ci)" ON)
option(UAVSIM_PYTHON "build the Python package into build/python (pybind11, tools/python)" ON)
option(UAVSIM_AVX2 "compile for AVX2 where the compiler and this machine have it (x86-64)" ON)
option(UAVSIM_LTO "link-time optimisation (ThinLTO) where the compiler is clang" ON)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# the static libraries also go into shared objects (controller plugins, the Python module)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "build type" FORCE)
endif()
# the executable lands at build/uavsim
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

add_compile_options(-Wall -Wextra -Wpedantic -Wshadow
  # no fused multiply-add contraction: same scene, same bytes (Box2D does the same)
  -ffp-contract=off)
if(UAVSIM_WERROR)
  add_compile_options(-Werror)
endif()
# AVX2, as MuJoCo's MUJOCO_ENABLE_AVX does for AVX: the VEX three-operand forms of every vector
# and scalar floating-point instruction, and wider vectorisation (about 15 % fewer instructions
# a swarm tick: README "Scale"). The trajectories do not change: IEEE sums, products, quotients
# and square roots round the same in any register width, and fused multiply-add stays off
# (-mno-fma: Eigen's packet math calls fma intrinsics itself where __FMA__ is defined, which
# -ffp-contract=off does not reach). The golden hashes hold on both builds. The binary then
# needs an AVX2 CPU, so it is compiled so only where the building machine has one (a build runs
# where it was built); moved to one without, the CLI and the Python module say so
# (sim/cpu_check.h).
set(UAVSIM_AVX2_ACTIVE OFF)
if(UAVSIM_AVX2 AND CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$" AND NOT CMAKE_CROSSCOMPILING)
  include(CheckCXXSourceRuns)
  set(CMAKE_REQUIRED_FLAGS -mavx2)
  check_cxx_source_runs(
    "int main() { __builtin_cpu_init(); return __builtin_cpu_supports(\"avx2\") ? 0 : 1; }"
    UAVSIM_HOST_HAS_AVX2)
  unset(CMAKE_REQUIRED_FLAGS)
  if(UAVSIM_HOST_HAS_AVX2)
    add_compile_options(-mavx2 -mno-fma)
    set(UAVSIM_AVX2_ACTIVE ON)
  endif()
endif()
message(STATUS "uavsim: AVX2 ${UAVSIM_AVX2_ACTIVE}")
if(UAVSIM_SANITIZE)
  # UBSan without its per-dereference checks: null and object-size are what ASan already reports
  # (as SEGV or heap-buffer-overflow), alignment cannot fault on x86-64, and vptr needs RTTI
  # lookups on every member call. With them, an optimised TU takes ~5x longer to compile (127 s
  # against 28 s for sim/run_format.cpp): most of CI's time. Overflow, shift, bounds, float-cast,
  # bool/enum loads and unreachable stay on. -O1 (tools/test --sanitize) for the same reason.
  set(UAVSIM_SANITIZERS -fsanitize=address,undefined
      -fno-sanitize=alignment,null,vptr,object-size)
  add_compile_options(${UAVSIM_SANITIZERS} -fno-omit-frame-pointer)
  add_link_options(${UAVSIM_SANITIZERS})
endif()

# Link-time optimisation (ThinLTO) with clang: the planner's calls into the primitive tables and
# the model cross translation units, and inlined across them the swarm ticks run 1.07-1.08x
# faster with the outputs the same to the byte (README "Scale"). Not with g++, whose LTO ran the
# swarms 0.99x (docs/performance.md), nor in the sanitizer and fuzz builds.
set(UAVSIM_LTO_ACTIVE OFF)
if(UAVSIM_LTO AND CMAKE_CXX_COMPILER_ID MATCHES "Clang" AND NOT UAVSIM_SANITIZE AND NOT UAVSIM_FUZZ)
  include(CheckIPOSupported)
  check_ipo_supported(RESULT UAVSIM_IPO_SUPPORTED OUTPUT UAVSIM_IPO_OUTPUT LANGUAGES C CXX)
  if(UAVSIM_IPO_SUPPORTED)
    set(CMAKE_INTERPROCEDURAL_OPTIMIZATION ON)
    set(UAVSIM_LTO_ACTIVE ON)
  else()
    message(WARNING "uavsim: no link-time optimisation with this toolchain: ${UAVSIM_IPO_OUTPUT}")
  endif()
endif()
message(STATUS "uavsim: link-time optimisation ${UAVSIM_LTO_ACTIVE}")
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang" AND CMAKE_BUILD_TYPE STREQUAL "Release"
   AND NOT UAVSIM_SANITIZE)
  # a plain `cmake` takes the system's default compiler; tools/build picks clang++ where it is
  message(STATUS "uavsim: ${CMAKE_CXX_COMPILER_ID} build: the same outputs, but clang++ with "
                 "link-time optimisation runs the swarms 1.11-1.12x faster (tools/build picks "
                 "it, or configure with CXX=clang++ CC=clang)")
endif()

find_package(PkgConfig REQUIRED)
# Bullet's double-precision build: its pkg-config file adds -DBT_USE_DOUBLE_PRECISION
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet-float64)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 2.1 REQUIRED)
find_package(Threads REQUIRED)
find_package(ZLIB REQUIRED)
# trajectory.h5 (Debian's serial libhdf5-dev)
find_package(HDF5 REQUIRED COMPONENTS C)
find_library(LODEPNG_LIBRARY lodepng REQUIRED)
find_path(LODEPNG_INCLUDE_DIR lodepng.h REQUIRED)
add_library(lodepng::lodepng UNKNOWN IMPORTED)
set_target_properties(lodepng::lodepng PROPERTIES
  IMPORTED_LOCATION ${LODEPNG_LIBRARY}
  INTERFACE_INCLUDE_DIRECTORIES ${LODEPNG_INCLUDE_DIR})

include(CTest)  # defines BUILD_TESTING (the render bench reuses a test fixture)

if(UAVSIM_FUZZ)
  # the fuzz build instruments every library (libFuzzer coverage, ASan, UBSan), so the target links
  # the same libraries as the simulator instead of keeping its own list of their sources
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "UAVSIM_FUZZ needs clang (libFuzzer): configure with CC=clang CXX=clang++")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()
add_subdirectory(models)
add_subdirectory(planner)
add_subdirectory(sim)
if(UAVSIM_RENDER)
  add_subdirectory(sim/render)
endif()
add_subdirectory(tools)
add_subdirectory(tools/examples)
if(UAVSIM_VIEWER)
  add_subdirectory(tools/viewer)
endif()
if(UAVSIM_PYTHON)
  add_subdirectory(tools/python)
endif()

if(BUILD_TESTING)
  find_package(GTest REQUIRED)
  include(GoogleTest)
  # one small function to add a test binary (Box2D/MuJoCo style):
  #   uavsim_add_test(name SOURCES a.cpp ... LIBS lib ... [LABELS slow ...] [TIMEOUT seconds])
  function(uavsim_add_test name)
    cmake_parse_arguments(T "" "TIMEOUT" "SOURCES;LIBS;LABELS" ${ARGN})
    add_executable(${name} ${T_SOURCES})
    target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
    target_compile_definitions(${name} PRIVATE
      UAVSIM_SOURCE_DIR="${CMAKE_SOURCE_DIR}" UAVSIM_BINARY_DIR="${CMAKE_BINARY_DIR}")
    set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
    set(props)
    if(T_LABELS)
      list(APPEND props LABELS "${T_LABELS}")
    endif()
    if(T_TIMEOUT)
      list(APPEND props TIMEOUT ${T_TIMEOUT})
    endif()
    if(props)
      gtest_discover_tests(${name} WORKING_DIRECTORY ${CMAKE_SOURCE_DIR} DISCOVERY_TIMEOUT 60
                           PROPERTIES ${props})
    else()
      gtest_discover_tests(${name} WORKING_DIRECTORY ${CMAKE_SOURCE_DIR} DISCOVERY_TIMEOUT 60)
    endif()
  endfunction()
  add_subdirectory(tests)
endif()
if(UAVSIM_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
