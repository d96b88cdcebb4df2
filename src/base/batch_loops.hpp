// Loops over a batch of cells (structure of arrays) that the compiler vectorises: the hints
// they carry, and the two compilations of such a loop on x86-64.
#pragma once

#include "base/vec.hpp"

#include <cstdint>
#include <cstring>

// the loops over axes and quasi-particles inside a loop over a batch: unrolled before the
// vectoriser sees the batch loop
#if defined(__GNUC__) && !defined(__clang__)
#define LPM_UNROLL _Pragma("GCC unroll 8")
#elif defined(__clang__)
#define LPM_UNROLL _Pragma("unroll")
#else
#define LPM_UNROLL
#endif

// A loop over a batch compiled three times: for the baseline x86-64 (SSE2, 2 doubles a vector),
// for AVX2 (4) and for AVX-512 (8), and the best the processor has runs. Without FMA: every
// operation is the same IEEE operation in each, in the same order, so the same bits
// (tests/unit_core.cpp and unit_collision_batch.cpp run all three).
#if defined(__x86_64__) && defined(__GNUC__)
#define LPM_HAVE_AVX2_CODE 1
#define LPM_TARGET_AVX2 __attribute__((target("avx2")))
#if defined(__clang__)
#define LPM_TARGET_AVX512 __attribute__((target("avx2,avx512f,avx512dq,avx512vl")))
#else  // (GCC would use 256-bit vectors unless told)
#define LPM_TARGET_AVX512 __attribute__((target("avx2,avx512f,avx512dq,avx512vl,prefer-vector-width=512")))
#endif
#else
#define LPM_HAVE_AVX2_CODE 0
#define LPM_TARGET_AVX2
#define LPM_TARGET_AVX512
#endif

// a loop over the cells of a batch, whose iterations are independent (GCC; clang vectorises
// these loops by itself where it can, and warns where a requested vectorisation fails, as under
// the fuzz build's sanitizers)
#if defined(_OPENMP) && !defined(__clang__)
#define LPM_SIMD _Pragma("omp simd")
// the same with a running minimum `lo` and maxima `hi`, `hi2` (exact in any order)
#define LPM_PRAGMA(text) _Pragma(#text)
#define LPM_SIMD_MIN_MAX(lo, hi, hi2) LPM_PRAGMA(omp simd reduction(min : lo) reduction(max : hi, hi2))
// the same with a running bitwise or `any`
#define LPM_SIMD_OR(any) LPM_PRAGMA(omp simd reduction(| : any))
// the same with two running bitwise ors
#define LPM_SIMD_OR2(a, b) LPM_PRAGMA(omp simd reduction(| : a, b))
// the same with running integer sums (exact in any order)
#define LPM_SIMD_SUMS(...) LPM_PRAGMA(omp simd reduction(+ : __VA_ARGS__))
#else
#define LPM_SIMD
#define LPM_SIMD_MIN_MAX(lo, hi, hi2)
#define LPM_SIMD_OR(any)
#define LPM_SIMD_OR2(a, b)
#define LPM_SIMD_SUMS(...)
#endif

// a loop over cells with no dependence between iterations whose body calls lambdas that capture
// by reference: GCC's `omp simd` would privatise their closures into per-lane arrays and give up,
// so GCC is told only that the iterations are independent (diffusion's merge_lanes)
#if defined(__GNUC__) && !defined(__clang__)
#define LPM_IVDEP _Pragma("GCC ivdep")
#else
#define LPM_IVDEP
#endif

namespace lpm {

// Eigen's order for the sum of D terms (its unrolled reduction halves the range), so that a
// reduction written out in a batch loop gives the bits of squaredNorm, dot and trace: x0 + x1, x0 + (x1 + x2).
template <int D>
LPM_HOT_INLINE double eigen_order_sum(const double (&x)[D]) {
    static_assert(D == 2 || D == 3, "2-D and 3-D lattices only");
    if constexpr (D == 2) return x[0] + x[1];
    else return x[0] + (x[1] + x[2]);
}

// std::nextafter(x, 0.0) for a positive finite x, the largest double below it, without a call
// into libm (a batch loop's setup made one per batch): the bits of such a double, less one.
inline double just_below_positive(double x) {
    std::uint64_t bits;
    std::memcpy(&bits, &x, sizeof bits);
    bits -= 1;
    std::memcpy(&x, &bits, sizeof x);
    return x;
}

// floor(x) for |x| < 2^52 without the integer conversion, which has no vector form for doubles
// on AVX2: x rounded to an integer by adding and taking away 2^52 (with x's sign), less 1 where
// that rounded up. Exact, and exact_floor's value (model/displacement.hpp) but that -0 gives +0.
LPM_HOT_INLINE double floor_below_2_52(double x) {
    constexpr double kTwo52 = 4503599627370496.0;
    const double big = x < 0 ? -kTwo52 : kTwo52;
    const double nearest = (x + big) - big;
    return nearest > x ? nearest - 1.0 : nearest;
}

// Which compilation of a batch loop runs: the best the processor has, or at most AVX2, or the
// baseline (tests, which compare them).
enum class BatchCode { best, avx2, baseline };
// A batch loop's compilations.
enum class BatchBuild { baseline, avx2, avx512 };

inline bool has_avx2() {
#if LPM_HAVE_AVX2_CODE
    static const bool avx2 = __builtin_cpu_supports("avx2");
    return avx2;
#else
    return false;
#endif
}

inline bool has_avx512() {
#if LPM_HAVE_AVX2_CODE
    static const bool avx512 = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("avx512f") &&
                               __builtin_cpu_supports("avx512dq") && __builtin_cpu_supports("avx512vl");
    return avx512;
#else
    return false;
#endif
}

// The compilation that `code` runs on this processor.
inline BatchBuild batch_build(BatchCode code) {
    if (code == BatchCode::baseline || !has_avx2()) return BatchBuild::baseline;
    if (code == BatchCode::best && has_avx512()) return BatchBuild::avx512;
    return BatchBuild::avx2;
}

// Its name, for the tests' messages.
inline const char* batch_build_name(BatchCode code) {
    switch (batch_build(code)) {
        case BatchBuild::avx512: return "AVX-512";
        case BatchBuild::avx2: return "AVX2";
        default: return "baseline";
    }
}

}  // namespace lpm
