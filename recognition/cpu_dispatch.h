#ifndef OBJMEM_RECOGNITION_CPU_DISPATCH_H_
#define OBJMEM_RECOGNITION_CPU_DISPATCH_H_

// Marks a hot kernel to be compiled three times, for AVX-512 (x86-64-v4),
// AVX2 and the x86-64 baseline; the dynamic loader picks one for the CPU it
// runs on. No machine is assumed to have more than SSE2. Floating-point
// results are identical in every clone: the build disables FMA contraction
// (-ffp-contract=off) and the kernels use only correctly rounded operations.
// ThreadSanitizer builds do without: it instruments the ifunc resolvers,
// which run before its runtime exists, and the process dies at load.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && \
    !defined(__SANITIZE_THREAD__)
#define OBJMEM_CPU_DISPATCH \
  __attribute__((target_clones("arch=x86-64-v4", "avx2", "default")))
#else
#define OBJMEM_CPU_DISPATCH
#endif

#endif  // OBJMEM_RECOGNITION_CPU_DISPATCH_H_
