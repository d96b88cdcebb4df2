// Recombination [2.11-2.15]: the lump that the sums of the pieces entering one cell make
// (model/piece_sums.hpp), one cell at a time (finish) or for a batch of cells (LumpBatch).
#pragma once

#include "base/batch_loops.hpp"
#include "base/cell_array.hpp"
#include "base/vec.hpp"
#include "model/piece_sums.hpp"
#include "scene/config.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace lpm {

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
// conservative_dispersion on the principal axes (model/dispersion.hpp), in the same
// order, so the same bits (tests/unit_core.cpp compares them). The conservative dispersion on the
// symmetric root takes the batch's moments and then conservative_dispersion itself lane by lane.
// A cell that needs one of their
// special cases (paper: |V| = 0 or v-bar ~ 0; conservative: Sigma = 0) is marked `special` and
// left to the one-cell code.
template <int D>
struct LumpBatch {
    static constexpr int kSize = 64;          // a word of the recombiner's marks
    static constexpr int kMaxQuasi = 2 * D + 1;  // the conservative reading's points (the paper's: 3)
    int size = 0;
    int quasi = 3;  // quasi-particles per cell: 3 (paper [2.16]) or 2D + 1 (conservative)
    // in: the cells' sums gathered lane by lane (load), unless finish reads a block of them in place
    SumsBlock<D> gathered;
    // out: the lump (LumpMoments, the whole Sigma) and its quasi-particles (QuasiParticles)
    double count[kSize], mean[D][kSize], covariance[D][D][kSize], offset[D][kSize];
    double lump_velocity[D][kSize], fraction[kMaxQuasi][kSize], quasi_velocity[kMaxQuasi][D][kSize];
    // doubles, so that a vector holds the same cells as the values' (a bool array would make it 16
    // cells wide): nonfinite 0 where every moment is finite (finish's test in recombine_cell),
    // else NaN; special 1 where the dispersion's special cases apply, else 0
    double nonfinite[kSize];
    double special[kSize];

    void load(int i, const PieceSums<D>& sums) { gathered.set(i, sums); }

    // Where finish writes the lump and its quasi-particles, lanes [0, size) from each pointer: the
    // batch's own arrays above (own_outputs), or, for a word of consecutive cells, the next
    // state's arrays where those cells lie (LumpState::run_outputs), which saves copying them.
    struct Outputs {
        double* count;
        double *mean[D], *covariance[D][D], *offset[D], *lump_velocity[D];
        double* fraction[kMaxQuasi];
        double* quasi_velocity[kMaxQuasi][D];
    };
    Outputs own_outputs() {
        Outputs out;
        out.count = count;
        for (int a = 0; a < D; ++a) {
            out.mean[a] = mean[a];
            out.offset[a] = offset[a];
            out.lump_velocity[a] = lump_velocity[a];
            for (int b = 0; b < D; ++b) out.covariance[a][b] = covariance[a][b];
        }
        for (int k = 0; k < kMaxQuasi; ++k) {
            out.fraction[k] = fraction[k];
            for (int a = 0; a < D; ++a) out.quasi_velocity[k][a] = quasi_velocity[k][a];
        }
        return out;
    }

    // finish [2.11-2.15] and the dispersion [2.16-2.18] for cells [0, size): the paper's, or
    // (`conservative`) the conservative one on the sigma axes `axes`; `half_spacing` keeps the
    // offsets inside their cells. Out of line (model/recombination.cpp), compiled there with the
    // flags its vectorised loops need.
    void finish(const Vec<D>& half_spacing, bool conservative, SigmaAxes axes = SigmaAxes::Principal,
                BatchCode code = BatchCode::best) {
        finish(gathered, own_outputs(), half_spacing, conservative, axes, code);
    }
    // The same for the sums `in` (lanes [0, size)), read where they are, into `out`.
    void finish(const SumsBlock<D>& in, const Outputs& out, const Vec<D>& half_spacing, bool conservative,
                SigmaAxes axes, BatchCode code = BatchCode::best);
    // After finish(): whether no lane is left to the one-cell code (special or not finite).
    bool ordinary() const {
        double any = 0;
        for (int i = 0; i < size; ++i) any += special[i] + nonfinite[i];
        return any == 0;
    }

private:
    // What the vectorised loop does after the moments: the paper's dispersion, the conservative one
    // on the principal axes, or only the conservative special case (on the symmetric root: the
    // points then come from conservative_dispersion lane by lane).
    enum class Form { paper, principal, moments };
    template <Form F>
    void run(const SumsBlock<D>& in, const Outputs& out, const Vec<D>& half_spacing, BatchBuild build);
    template <Form F>
    void cells_avx512(const SumsBlock<D>& in, const Outputs& out, const Vec<D>& half_spacing);
    template <Form F>
    void cells_avx2(const SumsBlock<D>& in, const Outputs& out, const Vec<D>& half_spacing);
    template <Form F>
    void cells_baseline(const SumsBlock<D>& in, const Outputs& out, const Vec<D>& half_spacing);
    template <Form F>
    void cells(const SumsBlock<D>& in, const Outputs& out, const Vec<D>& half_spacing);
    void disperse_paper(const Outputs& out, int i, double n, double speed, double mean_norm2);
    void disperse_conservative(const Outputs& out, int i);
    void disperse_each(const Outputs& out, SigmaAxes axes);
};

}  // namespace lpm
