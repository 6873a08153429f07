#pragma once
// The vector kernels are built three times, for AVX-512 (x86-64-v4), AVX2 with FMA (x86-64-v3) and
// x86-64's baseline, and the loader picks the widest the processor runs (GCC's function
// multiversioning). Each clone runs the same expressions in the same order, element by element, and
// no clone contracts a * b + c into an FMA (-ffp-contract=off): every clone gives the same bits, so
// a result does not depend on the processor it ran on. The fused multiply-adds the code asks for
// (std::fma, base/exponential.hpp) are exact by definition: an instruction in GCC's first two
// clones, a call to the C library's fma in the third and in clang's builds, the same bits.
//
// AVX-512 pays on the development machine (AMD EPYC, Zen 5): the dry step's pair kernel runs 9 %
// faster in its 8-wide clone than in the 4-wide one (bench/RESULTS.md). The loads of the pair
// kernel are emulated gathers (scalar loads and inserts) in every clone: GCC's cost model does not
// use the processors' gather instructions here, which are slower than the scalar loads on AMD's
// cores.
//
// AGGLO_VECTOR_CLONES marks a plain function, AGGLO_TEMPLATE_CLONES a function template. Clang
// multiversions neither templates ("not yet supported") nor x86-64-v4: its builds (the fuzz
// preset) take AVX2 or the baseline for plain functions and the baseline for templates.
#if defined(__clang__)
#define AGGLO_VECTOR_CLONES __attribute__((target_clones("avx2", "default")))
#define AGGLO_TEMPLATE_CLONES
#else
#define AGGLO_VECTOR_CLONES \
  __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#define AGGLO_TEMPLATE_CLONES AGGLO_VECTOR_CLONES
#endif
