// sim/cpu_check.cpp: compiled without AVX (sim/CMakeLists.txt), whatever the rest of the build
// uses; UAVSIM_BUILT_FOR_AVX2 says what the rest was compiled for.
#include "sim/cpu_check.h"

namespace uavsim {

bool built_for_avx2() {
#if defined(UAVSIM_BUILT_FOR_AVX2)
  return true;
#else
  return false;
#endif
}

std::string cpu_mismatch() {
#if (defined(__x86_64__) || defined(__i386__)) && (defined(__GNUC__) || defined(__clang__))
  __builtin_cpu_init();
  if (built_for_avx2() && !__builtin_cpu_supports("avx2"))
    return "this uavsim was built for AVX2 (the build's UAVSIM_AVX2 option) and this CPU has no "
           "AVX2; rebuild on this machine, or configure with -DUAVSIM_AVX2=OFF";
#endif
  return {};
}

}  // namespace uavsim
