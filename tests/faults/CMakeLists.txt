# tests/faults: faults and hostile inputs through the real binary (issue 11): full and read-only
# disks (small tmpfs mounts when the test runs as root, else skipped with the reason), signals in
# each phase, FIFOs, directories and symlink loops where files are read, output places checked
# before the work, concurrent runs, seeds, sweeps with nothing to check, memory before rejection.
uavsim_add_test(faults_test
  SOURCES faults_test.cpp
  LIBS uavsim_sim lodepng::lodepng
  LABELS faults)
add_dependencies(faults_test uavsim)
if(UAVSIM_RENDER)
  target_compile_definitions(faults_test PRIVATE UAVSIM_TEST_RENDER=1)
endif()
