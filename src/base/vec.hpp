// Small fixed-size vectors of the dimension-generic core.
#pragma once

#include <Eigen/Core>

// For the few small functions of the per-piece path that the compiler's size heuristics would
// leave out of line (a call and a struct returned through memory per piece).
// LPM_HOT_LAMBDA does the same for a lambda (after its parameter list). LPM_COLD keeps the
// work of an optional stage out of line, so that the hot path of a step without it stays small;
// LPM_COLD_LAMBDA does that for a lambda.
#if defined(__GNUC__) || defined(__clang__)
#define LPM_HOT_INLINE inline __attribute__((always_inline))
#define LPM_HOT_LAMBDA __attribute__((always_inline))
#define LPM_COLD __attribute__((noinline))
#define LPM_COLD_LAMBDA __attribute__((noinline))
#else
#define LPM_HOT_INLINE inline
#define LPM_HOT_LAMBDA
#define LPM_COLD
#define LPM_COLD_LAMBDA
#endif

namespace lpm {

template <int D>
using Vec = Eigen::Matrix<double, D, 1>;
template <int D>
using Mat = Eigen::Matrix<double, D, D>;

// Entries of a symmetric D x D matrix stored packed: the diagonal first, then (a, b), a < b.
template <int D>
constexpr int kSymmetricEntries = D * (D + 1) / 2;

template <int D>
constexpr int packed_index(int a, int b) {
    if (a == b) return a;
    if (a > b) { const int t = a; a = b; b = t; }
    // off-diagonal pairs in order (0,1), (0,2), ..., (1,2), ...
    int index = D;
    for (int row = 0; row < a; ++row) index += D - 1 - row;
    return index + (b - a - 1);
}

}  // namespace lpm
