#pragma once

// PIPESCAN_VECTOR_CLONES before a function builds it for AVX-512, AVX2 and the x86-64
// baseline, and the loader picks one for the processor (GCC on x86-64; elsewhere, and where
// PIPESCAN_NO_VECTOR_CLONES is defined, the one default build). A unit that uses it is built
// with -ffp-contract=off, so that no clone fuses a * b + c and every clone gives the bits of
// the scalar formulas.
#if defined(PIPESCAN_NO_VECTOR_CLONES) || !defined(__GNUC__) || defined(__clang__) || \
    !defined(__x86_64__)
#define PIPESCAN_VECTOR_CLONES
#else
#define PIPESCAN_VECTOR_CLONES __attribute__((target_clones("avx512f", "avx2", "default")))
#endif
