# the command line: one source per subcommand, all always built. Without the renderer
# (-DUAVSIM_RENDER=OFF) `uavsim render` still exists and says how it was built.
add_library(uavsim_cli STATIC
  cli_common.cpp
  cmd_check.cpp
  cmd_plot.cpp
  cmd_render.cpp
  cmd_run.cpp
  cmd_study.cpp
  cmd_sweep.cpp
  cmd_view.cpp
  out_dir.cpp
  sweep_ranks.cpp
  view_pack.cpp)
target_link_libraries(uavsim_cli PUBLIC uavsim_sim CLI11::CLI11 Threads::Threads ${CMAKE_DL_LIBS})
# uavsim view reads the viewer's bundle from the build (or $UAVSIM_VIEWER_DIR)
target_compile_definitions(uavsim_cli PRIVATE UAVSIM_VIEWER_BUILD_DIR="${CMAKE_BINARY_DIR}/viewer"
                                              UAVSIM_VERSION="${PROJECT_VERSION}"
                                              # uavsim study draws study.png with plot_study.py
                                              UAVSIM_TOOLS_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
                                              # uavsim plot runs the source tree's plot tool
                                              UAVSIM_PLOT_SCRIPT="${PROJECT_SOURCE_DIR}/tools/plot.py")
if(UAVSIM_RENDER)
  target_link_libraries(uavsim_cli PUBLIC uavsim_render)
  target_compile_definitions(uavsim_cli PUBLIC UAVSIM_WITH_RENDER=1)
endif()
add_executable(uavsim uavsim.cpp)
target_link_libraries(uavsim PRIVATE uavsim_cli)
# `mpirun -n P uavsim sweep ...`: the sweep over MPI ranks (tools/mpi_sweep.cpp) lives in a
# second executable, uavsim-mpi, which uavsim exec()s under an MPI launcher. uavsim itself (and
# uavsim_cli, which the Python module and the tests link) carries no MPI, so it runs where no
# MPI library is installed.
option(UAVSIM_MPI "build uavsim-mpi: `uavsim sweep` over MPI ranks (Open MPI: libopenmpi-dev)" ON)
if(UAVSIM_MPI)
  find_package(MPI REQUIRED COMPONENTS C)
  add_executable(uavsim-mpi uavsim.cpp mpi_sweep.cpp)
  target_link_libraries(uavsim-mpi PRIVATE uavsim_cli MPI::MPI_C)
  target_compile_definitions(uavsim-mpi PRIVATE UAVSIM_MPI_BINARY=1)
  add_dependencies(uavsim uavsim-mpi)  # building uavsim builds the pair
endif()

if(UAVSIM_BENCH)
  find_package(benchmark REQUIRED)
  set(UAVSIM_BENCH_SOURCES benchmarks/sim_bench.cpp)
  # the render bench draws a synthetic run from the tests' fixture library
  set(UAVSIM_RENDER_BENCH OFF)
  if(UAVSIM_RENDER AND BUILD_TESTING)
    list(APPEND UAVSIM_BENCH_SOURCES benchmarks/render_bench.cpp)
    set(UAVSIM_RENDER_BENCH ON)
  endif()
  add_executable(uavsim_bench ${UAVSIM_BENCH_SOURCES})
  target_link_libraries(uavsim_bench PRIVATE uavsim_sim benchmark::benchmark benchmark::benchmark_main)
  if(UAVSIM_RENDER_BENCH)
    target_link_libraries(uavsim_bench PRIVATE uavsim_render uavsim_run_fixture)
  endif()
  target_compile_definitions(uavsim_bench PRIVATE UAVSIM_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  set_target_properties(uavsim_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
endif()
