// tests/tools/abi_plugin.cpp: plugins the loader must refuse before calling into them, built for
// another plugin interface (ABI_VERSION defined) or before there were versions (not defined).
// Neither includes uavsim's headers (which would give it this build's version), and the entry
// point aborts: a test passes only if the loader never calls it.
#include <cstdlib>

#if defined(ABI_VERSION)
extern "C" int uavsim_plugin_abi() { return ABI_VERSION; }
#endif

extern "C" void uavsim_plugin_register(void*) { std::abort(); }
