// With the C++ runtime linked statically, each load of the FMU carries its own copy of
// libstdc++'s emergency exception-handling pool, which libstdc++ never frees (the shared
// runtime lives until the process ends). A host that loads and unloads the FMU many times would
// lose that memory every time, so release it when the library is unloaded.
#include <cstddef>  // defines __GLIBCXX__ when the runtime is libstdc++

#if defined(SPINFLIGHT_FMU_STATIC_LIBSTDCXX) && defined(__GLIBCXX__)

namespace __gnu_cxx {
void __freeres() noexcept;  // defined in libstdc++ (eh_alloc.cc)
}

namespace {

__attribute__((destructor)) void release_runtime_pools() { __gnu_cxx::__freeres(); }

}  // namespace

#endif
