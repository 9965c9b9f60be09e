#ifndef OBJMEM_RECOGNITION_CPU_DISPATCH_H_
#define OBJMEM_RECOGNITION_CPU_DISPATCH_H_

// Marks a hot kernel to be compiled twice, for AVX2 and for the x86-64
// baseline; the dynamic loader picks one for the CPU it runs on. No machine
// is assumed to have more than SSE2. Floating-point results are identical in
// both clones: the build disables FMA contraction (-ffp-contract=off).
// ThreadSanitizer builds do without: it instruments the ifunc resolvers,
// which run before its runtime exists, and the process dies at load.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && \
    !defined(__SANITIZE_THREAD__)
#define OBJMEM_CPU_DISPATCH __attribute__((target_clones("avx2", "default")))
#else
#define OBJMEM_CPU_DISPATCH
#endif

#endif  // OBJMEM_RECOGNITION_CPU_DISPATCH_H_
