// The eigenpairs of a symmetric D x D matrix (the velocity covariance Sigma of a lump), for the
// conservative dispersion's principal axes (model/dispersion.hpp). Written without branches,
// every value computed and then selected, so that the same functions run one cell at a time and
// vectorised over a batch of cells (model/recombination.cpp, LumpBatch), with the same bits.
#pragma once

#include "base/batch_loops.hpp"
#include "base/vec.hpp"

#include <cmath>

namespace lpm {

// Sweeps of the cyclic Jacobi method for a 3 x 3 matrix. Each sweep makes one rotation per pair
// (0,1), (0,2), (1,2); a pair whose entry is negligible against both diagonal entries
// (100 |a_pq| adds nothing to either) is set to 0 and not rotated, so a converged matrix stays as
// it is. Convergence is quadratic: in a million random, nearly degenerate, rank-deficient and
// badly scaled covariances no matrix changed in a sixth sweep (tests/unit_core.cpp checks that
// for the same kinds).
constexpr int kJacobiSweeps = 5;

// One Jacobi rotation in the plane (P, Q) of the symmetric matrix `a` (upper triangle: a[i][j],
// i < j, holds both entries), accumulated into the columns of `v`. The rotation is jacobi_eigen_2's:
// t = tan(theta), the smaller root of t^2 + 2 tau t - 1 = 0 (|theta| <= pi/4).
template <int P, int Q>
LPM_HOT_INLINE void jacobi_rotation(double (&a)[3][3], double (&v)[3][3]) {
    static_assert(P < Q && Q < 3, "a pair of the upper triangle");
    constexpr int O = 3 - P - Q;  // the third index
    constexpr int OP_row = O < P ? O : P, OP_col = O < P ? P : O;
    constexpr int OQ_row = O < Q ? O : Q, OQ_col = O < Q ? Q : O;
    const double apq = a[P][Q], app = a[P][P], aqq = a[Q][Q];
    const double g = 100 * std::fabs(apq);
    const bool rotate = !((std::fabs(app) + g == std::fabs(app)) & (std::fabs(aqq) + g == std::fabs(aqq)));
    const double tau = (aqq - app) / (2 * (rotate ? apq : 1.0));
    const double t = (tau >= 0 ? 1.0 : -1.0) / (std::fabs(tau) + std::sqrt(1 + tau * tau));
    const double c = 1 / std::sqrt(1 + t * t), s = t * c;
    const double rotated_pp = app - t * apq, rotated_qq = aqq + t * apq;
    a[P][P] = rotate ? rotated_pp : app;
    a[Q][Q] = rotate ? rotated_qq : aqq;
    a[P][Q] = 0;
    const double aop = a[OP_row][OP_col], aoq = a[OQ_row][OQ_col];
    const double rotated_op = c * aop - s * aoq, rotated_oq = s * aop + c * aoq;
    a[OP_row][OP_col] = rotate ? rotated_op : aop;
    a[OQ_row][OQ_col] = rotate ? rotated_oq : aoq;
    LPM_UNROLL
    for (int i = 0; i < 3; ++i) {
        const double vp = v[i][P], vq = v[i][Q];
        const double rotated_p = c * vp - s * vq, rotated_q = s * vp + c * vq;
        v[i][P] = rotate ? rotated_p : vp;
        v[i][Q] = rotate ? rotated_q : vq;
    }
}

// The eigenpairs of the symmetric 3 x 3 matrix whose lower triangle is (m00; m10 m11; m20 m21 m22)
// (the triangle Eigen's self-adjoint solvers read): eigenvalues ascending in `values`, the
// eigenvectors orthonormal, vector k in column k of `vectors` (vectors[i][k]).
template <int Sweeps = kJacobiSweeps>
LPM_HOT_INLINE void jacobi_eigen_3(double m00, double m10, double m11, double m20, double m21, double m22,
                                   double (&values)[3], double (&vectors)[3][3]) {
    double a[3][3] = {{m00, m10, m20}, {0, m11, m21}, {0, 0, m22}};
    double v[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    LPM_UNROLL
    for (int sweep = 0; sweep < Sweeps; ++sweep) {
        jacobi_rotation<0, 1>(a, v);
        jacobi_rotation<0, 2>(a, v);
        jacobi_rotation<1, 2>(a, v);
    }
    double l[3] = {a[0][0], a[1][1], a[2][2]};
    // ascending by three compare-exchanges (0,1), (1,2), (0,1); equal values keep their order
    const auto exchange = [&](int i, int j) {
        const bool swap = l[i] > l[j];
        const double li = l[i], lj = l[j];
        l[i] = swap ? lj : li;
        l[j] = swap ? li : lj;
        LPM_UNROLL
        for (int r = 0; r < 3; ++r) {
            const double vi = v[r][i], vj = v[r][j];
            v[r][i] = swap ? vj : vi;
            v[r][j] = swap ? vi : vj;
        }
    };
    exchange(0, 1);
    exchange(1, 2);
    exchange(0, 1);
    LPM_UNROLL
    for (int k = 0; k < 3; ++k) {
        values[k] = l[k];
        LPM_UNROLL
        for (int r = 0; r < 3; ++r) vectors[r][k] = v[r][k];
    }
}

// The eigenpairs of the symmetric 2 x 2 matrix (a, b; b, c) by one Jacobi rotation, which
// diagonalises it exactly, in jacobi_eigen_3's form: eigenvalues ascending, vector k in column k.
LPM_HOT_INLINE void jacobi_eigen_2(double a, double b, double c, double (&values)[2], double (&vectors)[2][2]) {
    const bool rotate = b != 0;
    // t = tan(theta), the smaller root of t^2 + 2 tau t - 1 = 0 (|theta| <= pi/4)
    const double tau = (c - a) / (2 * (rotate ? b : 1.0));
    const double t = (tau >= 0 ? 1.0 : -1.0) / (std::fabs(tau) + std::sqrt(1 + tau * tau));
    const double rotated_cosine = 1 / std::sqrt(1 + t * t);
    const double rotated_sine = t * rotated_cosine;
    const double rotated_low = a - t * b, rotated_high = c + t * b;
    const double cosine = rotate ? rotated_cosine : 1.0, sine = rotate ? rotated_sine : 0.0;
    const double low = rotate ? rotated_low : a, high = rotate ? rotated_high : c;
    // columns (cos, -sin) for low and (sin, cos) for high, ascending
    const bool swap = low > high;
    const double minus_sine = -sine;
    values[0] = swap ? high : low;
    values[1] = swap ? low : high;
    vectors[0][0] = swap ? sine : cosine;
    vectors[1][0] = swap ? cosine : minus_sine;
    vectors[0][1] = swap ? cosine : sine;
    vectors[1][1] = swap ? minus_sine : cosine;
}

// The eigenpairs of a symmetric matrix, eigenvalues ascending, eigenvectors orthonormal columns.
// In 2-D one Jacobi rotation diagonalises it exactly (the iterative solver spent ~650
// instructions a cell on it); in 3-D the cyclic Jacobi method above (Eigen's tridiagonal QR
// iteration spent ~1100 instructions a cell and has no batch form). Jacobi's method is as
// accurate as the QR iteration where eigenvalues nearly coincide (tests/unit_core.cpp).
template <int D>
void symmetric_eigen(const Mat<D>& matrix, Vec<D>& values, Mat<D>& vectors) {
    double l[D], v[D][D];
    if constexpr (D == 2) jacobi_eigen_2(matrix(0, 0), 0.5 * (matrix(0, 1) + matrix(1, 0)), matrix(1, 1), l, v);
    else jacobi_eigen_3(matrix(0, 0), matrix(1, 0), matrix(1, 1), matrix(2, 0), matrix(2, 1), matrix(2, 2), l, v);
    for (int k = 0; k < D; ++k) {
        values[k] = l[k];
        for (int r = 0; r < D; ++r) vectors(r, k) = v[r][k];
    }
}

}  // namespace lpm
