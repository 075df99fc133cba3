// sim/cpu_check.h: whether this CPU has the instruction set the build was compiled for.
//
// With UAVSIM_AVX2 (CMakeLists.txt, on by default where the building machine has AVX2) every
// library is compiled with -mavx2. A binary copied to a machine without AVX2 would stop on an
// illegal instruction somewhere in its first tick; the command line and the Python module ask
// first and say what to do. This file's .cpp is compiled without AVX, so the question itself
// runs on any x86-64.
#pragma once

#include <string>

namespace uavsim {

// empty when this CPU runs this build, else the message (what is missing, how to rebuild)
std::string cpu_mismatch();
// whether the libraries were compiled for AVX2 (the UAVSIM_AVX2 option's outcome at configure)
bool built_for_avx2();

}  // namespace uavsim
