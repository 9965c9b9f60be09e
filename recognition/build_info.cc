#include "recognition/build_info.h"

#include "absl/strings/str_cat.h"
#include "build_commit.h"  // generated: OBJMEM_COMMIT

namespace objmem {

std::string_view SimdLevel() {
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && \
    !defined(__SANITIZE_THREAD__)
  // The order and the tests of the resolvers GCC writes for
  // OBJMEM_CPU_DISPATCH's target_clones: the highest level the CPU has.
  if (__builtin_cpu_supports("x86-64-v4")) return "x86-64-v4";
  if (__builtin_cpu_supports("avx2")) return "avx2";
  return "x86-64";
#elif defined(__x86_64__)
  return "x86-64 (no dispatch)";
#elif defined(__aarch64__)
  return "aarch64";
#else
  return "generic";
#endif
}

std::string BuildDescription() {
  return absl::StrCat(OBJMEM_VERSION, " (commit ", OBJMEM_COMMIT, ", ",
                      OBJMEM_BUILD_TYPE, ", SIMD ", std::string(SimdLevel()),
                      ")");
}

}  // namespace objmem
