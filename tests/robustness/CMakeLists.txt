# tests/robustness: determinism, invariance, tunnelling, numerical guard, bad input through the
# real binary, check/sweep, soak. Two binaries: robustness_test (quick, runs under
# `ctest -LE slow`) and robustness_slow_test (label "slow": golden hashes of every shipped scene,
# the one-hour soak, `uavsim check` over scenes/).
set(ROBUSTNESS_LIBS uavsim_sim lodepng::lodepng)
uavsim_add_test(robustness_test
  SOURCES determinism_test.cpp invariance_test.cpp tunnelling_test.cpp numerical_guard_test.cpp
          bad_input_test.cpp check_sweep_test.cpp fuzz_regression_test.cpp
          study_test.cpp sweep_wire_test.cpp mpi_sweep_test.cpp
  LIBS ${ROBUSTNESS_LIBS})
# the CLI cases run the real executable
add_dependencies(robustness_test uavsim)

uavsim_add_test(robustness_slow_test SOURCES golden_test.cpp soak_test.cpp LIBS ${ROBUSTNESS_LIBS}
                LABELS slow TIMEOUT 900)
add_dependencies(robustness_slow_test uavsim)

# mpi_sweep_test.cpp preloads this to see whether a plain run calls MPI_Init (it must not)
add_library(uavsim_mpi_init_trap MODULE data/mpi_init_trap.c)
set_target_properties(uavsim_mpi_init_trap PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
add_dependencies(robustness_test uavsim_mpi_init_trap)
