// sim/cpu_check.h: a build runs where it was built, and the check knows what it was built for.
#include "sim/cpu_check.h"

#include <gtest/gtest.h>

namespace uavsim {
namespace {

// the configure step compiles for AVX2 only where this machine has it, so here the check passes
TEST(CpuCheck, TheBuildingMachineRunsItsBuild) { EXPECT_EQ(cpu_mismatch(), ""); }

// this test is compiled like the libraries; the check's own file without AVX, told by CMake
// what the rest was compiled for: the two must agree
TEST(CpuCheck, KnowsWhatTheBuildWasCompiledFor) {
#if defined(__AVX2__)
  EXPECT_TRUE(built_for_avx2());
#else
  EXPECT_FALSE(built_for_avx2());
#endif
}

}  // namespace
}  // namespace uavsim
