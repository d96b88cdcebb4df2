// Recombination [2.11-2.15]: the moments of the pieces that enter one cell. Sums are taken about
// a reference (the first piece's velocity and offset), so identical pieces give sigma = 0 and
// v-bar = v exactly, and no large moment cancels against another [MODEL §3].
#pragma once

#include "base/cell_array.hpp"
#include "base/batch_loops.hpp"
#include "base/vec.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace lpm {

template <int D>
struct PieceSums {
    double count = 0;           // N = sum N^i
    Vec<D> reference_velocity = Vec<D>::Zero();
    Vec<D> reference_offset = Vec<D>::Zero();
    Vec<D> velocity = Vec<D>::Zero();   // sum N^i (v_i - v_ref)
    Vec<D> offset = Vec<D>::Zero();     // sum N^i (ds_i - ds_ref)
    Mat<D> velocity_square = Mat<D>::Zero();  // sum N^i (v_i - v_ref)(v_i - v_ref)^T

    // Pieces must arrive in the canonical order (source cell, then quasi-particle; binning:
    // input order). A piece with no particles is no piece: it sets no reference.
    LPM_HOT_INLINE void add(double n, const Vec<D>& v, const Vec<D>& ds) {
        if (n > 0) add_piece(n, v, ds);
    }
    // add() of a piece known to have particles (n > 0).
    LPM_HOT_INLINE void add_piece(double n, const Vec<D>& v, const Vec<D>& ds) {
#if defined(__GNUC__) || defined(__clang__)
        if constexpr (D == 2) return add_pairs(n, v, ds);
#endif
        if (count == 0) {
            reference_velocity = v;
            reference_offset = ds;
        }
        const Vec<D> dv = v - reference_velocity;
        count += n;
        velocity += n * dv;
        offset += n * (ds - reference_offset);
        // (n dv_a) dv_b entry by entry, the products Eigen's outer product forms (the same bits),
        // written out so that it inlines: in 3-D it had become a call per piece
        for (int b = 0; b < D; ++b)
            for (int a = 0; a < D; ++a) velocity_square(a, b) += (n * dv[a]) * dv[b];
    }
#if defined(__GNUC__) || defined(__clang__)
    // add() in 2-D on pairs of entries (a GCC and Clang vector of two doubles: SSE2 on x86-64,
    // NEON on AArch64; EIGEN_DONT_VECTORIZE keeps Eigen's own code scalar): the same operations
    // in the same order, so the same bits, in about half the instructions.
    LPM_HOT_INLINE void add_pairs(double n, const Vec<D>& v, const Vec<D>& ds) {
        typedef double Pair __attribute__((vector_size(16)));
        const auto load = [](const double* p) {
            Pair x;
            std::memcpy(&x, p, sizeof x);
            return x;
        };
        const auto store = [](double* p, Pair x) { std::memcpy(p, &x, sizeof x); };
        const Pair landed_velocity = load(v.data()), landed_offset = load(ds.data());
        if (count == 0) {
            store(reference_velocity.data(), landed_velocity);
            store(reference_offset.data(), landed_offset);
        }
        const Pair dv = landed_velocity - load(reference_velocity.data());
        const Pair weight = {n, n};
        const Pair weighted = weight * dv;
        count += n;
        store(velocity.data(), load(velocity.data()) + weighted);
        store(offset.data(), load(offset.data()) + weight * (landed_offset - load(reference_offset.data())));
        // column b of velocity_square (column-major): (n dv_a) dv_b
        const Pair column0 = {dv[0], dv[0]}, column1 = {dv[1], dv[1]};
        double* square = velocity_square.data();
        store(square, load(square) + weighted * column0);
        store(square + 2, load(square + 2) + weighted * column1);
    }
#endif
    // A whole lump of n particles with mean v, covariance `spread` and offset ds: the same sums
    // as its particles would give one by one (the packing overflow moves lumps, not pieces).
    void add_lump(double n, const Vec<D>& v, const Mat<D>& spread, const Vec<D>& ds) {
        if (!(n > 0)) return;
        add(n, v, ds);
        velocity_square.noalias() += n * spread;
    }
    // `weight` times another cell's sums (diffusion's passes, engine/diffusion_passes.hpp), taken
    // about this reference (an empty one takes the other's): with d = v_ref' - v_ref,
    // V += w (V' + N' d), Q += w (Q' + d V'^T + V' d^T + N' d d^T), likewise the offsets' V.
    LPM_HOT_INLINE void merge(const PieceSums& other, double weight) {
        const double n = weight * other.count;
        if (!(n > 0)) return;
        if (count == 0) {
            reference_velocity = other.reference_velocity;
            reference_offset = other.reference_offset;
            count = n;
            velocity = weight * other.velocity;
            offset = weight * other.offset;
            velocity_square = weight * other.velocity_square;
            return;
        }
        const Vec<D> dv = other.reference_velocity - reference_velocity;
        const Vec<D> weighted = weight * other.velocity;
        const Vec<D> half = weighted + (0.5 * n) * dv;  // d V'^T + V' d^T + N' d d^T = d h^T + h d^T
        count += n;
        velocity += weighted + n * dv;
        offset += weight * other.offset + n * (other.reference_offset - reference_offset);
        velocity_square.noalias() += weight * other.velocity_square + dv * half.transpose() + half * dv.transpose();
    }
};

// A PieceSums of zero bytes is the empty one: per-cell arrays of them start as untouched pages.
template <int D>
struct ZeroBytesAreValue<PieceSums<D>> : std::true_type {};

// The data of the paper's impact normal [3.19]: the incoming piece with the largest N (the first
// of equals in canonical order wins) and its offset. Kept only where collision.normal = paper.
template <int D>
struct NormalSums {
    double largest = 0;
    Vec<D> largest_offset = Vec<D>::Zero();

    void add(double n, const Vec<D>& ds) {
        if (n > largest) {
            largest = n;
            largest_offset = ds;
        }
    }
    // n ~ N^1 ds_1 - N^2 ds_2 - ... - N^m ds_m = 2 N^1 ds_1 - sum_i N^i ds_i, normalised; zero
    // when it vanishes (the collision then falls back to head-on).
    Vec<D> normal(const PieceSums<D>& sums) const {
        const Vec<D> total = sums.count * sums.reference_offset + sums.offset;
        const Vec<D> direction = 2.0 * largest * largest_offset - total;
        const double length = direction.norm();
        const double scale = largest * largest_offset.norm() + sums.count * sums.reference_offset.norm() +
                             sums.offset.norm();
        if (!(length > 1e-12 * scale)) return Vec<D>::Zero();
        return direction / length;
    }
};

template <int D>
struct LumpMoments {
    double count = 0;
    Vec<D> mean = Vec<D>::Zero();      // v-bar [2.12]
    double rms_speed = 0;              // |V| [2.11]
    Mat<D> covariance = Mat<D>::Zero();  // Sigma; its diagonal is sigma^2 of [2.15]
    Vec<D> offset = Vec<D>::Zero();    // ds [2.14]
};

template <int D>
struct ZeroBytesAreValue<NormalSums<D>> : std::true_type {};

// The lump that the pieces make; `half_spacing` keeps the offset inside [-dx/2, dx/2).
template <int D>
LPM_HOT_INLINE LumpMoments<D> finish(const PieceSums<D>& sums, const Vec<D>& half_spacing) {
    LumpMoments<D> lump;
    if (!(sums.count > 0)) return lump;  // N = 0: empty cell, every field 0
    const double n = sums.count;
    const Vec<D> mean_shift = sums.velocity / n;
    lump.count = n;
    lump.mean = sums.reference_velocity + mean_shift;
    // Sigma = <dv dv^T> - <dv><dv>^T, clamped where differences of variances go negative.
    lump.covariance = sums.velocity_square / n - mean_shift * mean_shift.transpose();
    for (int a = 0; a < D; ++a) lump.covariance(a, a) = std::max(lump.covariance(a, a), 0.0);
    // [2.11] |V|^2 = sum N^i |v_i|^2 / N = |v_ref|^2 + 2 v_ref . <dv> + <|dv|^2>
    const double mean_square = sums.reference_velocity.squaredNorm() +
                               2.0 * sums.reference_velocity.dot(mean_shift) +
                               sums.velocity_square.trace() / n;
    lump.rms_speed = std::sqrt(std::max(mean_square, lump.mean.squaredNorm()));
    if (sums.velocity_square.trace() == 0) lump.rms_speed = sums.reference_velocity.norm();
    lump.offset = sums.reference_offset + sums.offset / n;
    for (int a = 0; a < D; ++a) {
        // a convex combination of offsets in range; only round-off can push it out
        if (lump.offset[a] >= half_spacing[a]) lump.offset[a] = std::nextafter(half_spacing[a], 0.0);
        if (lump.offset[a] < -half_spacing[a]) lump.offset[a] = -half_spacing[a];
    }
    return lump;
}

// Recombination and dispersion for a batch of cells at once, entry by entry in arrays over the
// batch (structure of arrays), so that the loop over its cells has no calls and no branches and
// the compiler can vectorise it. The operations are those of finish and paper_dispersion, or of
// conservative_dispersion with the principal axes in 2-D (model/dispersion.hpp), in the same
// order, so the same bits (tests/unit_core.cpp compares them). A cell that needs one of their
// special cases (paper: |V| = 0 or v-bar ~ 0; conservative: Sigma = 0) is marked `special` and
// left to the one-cell code.
template <int D>
struct LumpBatch {
    static constexpr int kSize = 64;          // a word of the recombiner's marks
    static constexpr int kMaxQuasi = 2 * D + 1;  // the conservative reading's points (the paper's: 3)
    int size = 0;
    int quasi = 3;  // quasi-particles per cell: 3 (paper [2.16]) or 2D + 1 (conservative)
    // in: the cells' sums (PieceSums), the whole D x D matrix of velocity squares
    double count[kSize];
    double reference_velocity[D][kSize], reference_offset[D][kSize], velocity[D][kSize], offset_sum[D][kSize];
    double velocity_square[D][D][kSize];
    // out: the lump (LumpMoments, the whole Sigma) and its quasi-particles (QuasiParticles)
    double mean[D][kSize], covariance[D][D][kSize], offset[D][kSize];
    double lump_velocity[D][kSize], fraction[kMaxQuasi][kSize], quasi_velocity[kMaxQuasi][D][kSize];
    // doubles, so that a vector holds the same cells as the values' (a bool array would make it 16
    // cells wide): nonfinite 0 where every moment is finite (finish's test in recombine_cell),
    // else NaN; special 1 where the dispersion's special cases apply, else 0
    double nonfinite[kSize];
    double special[kSize];

    void load(int i, const PieceSums<D>& sums) {
        count[i] = sums.count;
        for (int a = 0; a < D; ++a) {
            reference_velocity[a][i] = sums.reference_velocity[a];
            reference_offset[a][i] = sums.reference_offset[a];
            velocity[a][i] = sums.velocity[a];
            offset_sum[a][i] = sums.offset[a];
            for (int b = 0; b < D; ++b) velocity_square[a][b][i] = sums.velocity_square(a, b);
        }
    }

    // finish [2.11-2.15] and the dispersion [2.16-2.18] for cells [0, size): the paper's, or
    // (`conservative`, 2-D only) the conservative one on the principal axes; `half_spacing` keeps
    // the offsets inside their cells. Out of line (model/recombination.cpp), compiled there with
    // the flags its vectorised loops need.
    void finish(const Vec<D>& half_spacing, bool conservative, BatchCode code = BatchCode::best);
    // After finish(): whether no lane is left to the one-cell code (special or not finite).
    bool ordinary() const {
        double any = 0;
        for (int i = 0; i < size; ++i) any += special[i] + nonfinite[i];
        return any == 0;
    }

private:
    template <bool Conservative>
    void cells_avx2(const Vec<D>& half_spacing);
    template <bool Conservative>
    void cells_baseline(const Vec<D>& half_spacing);
    template <bool Conservative>
    void cells(const Vec<D>& half_spacing);
    void disperse_paper(int i, double speed, double mean_norm2);
    void disperse_conservative(int i);
};

}  // namespace lpm
