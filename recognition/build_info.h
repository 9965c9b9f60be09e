#ifndef OBJMEM_RECOGNITION_BUILD_INFO_H_
#define OBJMEM_RECOGNITION_BUILD_INFO_H_

// What this build of objmem is: what `objmem --version`, `objmem-server
// --version` and GetMemoryInfo's server_version say. Thread-safe; never
// fails.

#include <string>
#include <string_view>

namespace objmem {

// The kernels' clone that the dynamic loader chose on this CPU (see
// cpu_dispatch.h): "x86-64-v4" (AVX-512), "avx2" or "x86-64" (the
// baseline); "x86-64 (no dispatch)" in a build without clones
// (clang, ThreadSanitizer), or the architecture's name elsewhere.
std::string_view SimdLevel();

// "0.1.0 (commit 5a28e35abcd1, Release, SIMD avx2)": the project's version,
// `git describe --always --dirty` of the source at build time ("unknown"
// outside a git checkout), CMake's build type and SimdLevel().
std::string BuildDescription();

}  // namespace objmem

#endif  // OBJMEM_RECOGNITION_BUILD_INFO_H_
