// TORSIM_AVX_CLONES, on the few functions whose arithmetic the right-hand side
// waits on (an implementation detail of the SDK and the engine; no stability
// promise to plugins).
#pragma once

/// On the right-hand side's three arithmetic kernels (both fingers'
/// kinematics, both contacts' geometry, the rolling constraint solve): GCC
/// compiles each twice, for the baseline x86-64 and for AVX, and the loader
/// picks the AVX clone where the CPU has it (an ifunc the compiler writes).
/// AVX's three-operand forms of the same SSE2 operations spare register
/// copies; target "avx" enables no fused multiply-add, so every operation
/// rounds as in the baseline and the bits are the same (kernels_test compares
/// the clones this CPU runs with the single-finger entry points, the same
/// code compiled for the baseline; what it earns: docs/benchmarks.md). Not
/// under clang or a sanitizer (whose runtime is not set up when an ifunc
/// resolver runs).
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && defined(__ELF__) && \
    !defined(__SANITIZE_ADDRESS__) && !defined(__SANITIZE_THREAD__)
#define TORSIM_AVX_CLONES __attribute__((target_clones("avx", "default")))
#else
#define TORSIM_AVX_CLONES
#endif
