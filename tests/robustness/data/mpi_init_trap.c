/* LD_PRELOADed by tests/robustness/mpi_sweep_test.cpp: any call of MPI_Init or MPI_Init_thread
   exits with status 42, so a test can tell whether a run tried to start MPI. */
#include <stdlib.h>

int MPI_Init(int* argc, char*** argv) {
  (void)argc;
  (void)argv;
  exit(42);
}

int MPI_Init_thread(int* argc, char*** argv, int required, int* provided) {
  (void)argc;
  (void)argv;
  (void)required;
  (void)provided;
  exit(42);
}
