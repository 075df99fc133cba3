# tests/robustness: determinism, invariance, tunnelling, numerical guard, bad input through the
# real binary, check/sweep, soak. Two binaries: robustness_test (quick, runs under
# `ctest -LE slow`) and robustness_slow_test (label "slow": golden hashes of every shipped scene,
# the one-hour soak, `uavsim check` over scenes/).
set(ROBUSTNESS_LIBS uavsim_sim lodepng::lodepng)
uavsim_add_test(robustness_test
  SOURCES determinism_test.cpp invariance_test.cpp tunnelling_test.cpp numerical_guard_test.cpp
          bad_input_test.cpp check_sweep_test.cpp fuzz_regression_test.cpp
  LIBS ${ROBUSTNESS_LIBS})
# the CLI cases run the real executable
add_dependencies(robustness_test uavsim)

# uavsim_add_test takes no test properties, so the slow binary is declared here by hand, the same
# way plus LABELS (gtest_discover_tests applies PROPERTIES to every test it finds)
add_executable(robustness_slow_test golden_test.cpp soak_test.cpp)
target_link_libraries(robustness_slow_test PRIVATE ${ROBUSTNESS_LIBS} GTest::gtest GTest::gtest_main)
target_compile_definitions(robustness_slow_test PRIVATE
  UAVSIM_SOURCE_DIR="${CMAKE_SOURCE_DIR}" UAVSIM_BINARY_DIR="${CMAKE_BINARY_DIR}")
set_target_properties(robustness_slow_test PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
add_dependencies(robustness_slow_test uavsim)
gtest_discover_tests(robustness_slow_test WORKING_DIRECTORY ${CMAKE_SOURCE_DIR} DISCOVERY_TIMEOUT 60
  PROPERTIES LABELS slow TIMEOUT 900)
