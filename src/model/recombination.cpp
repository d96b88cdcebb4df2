// Recombination's batch of cells (model/recombination.hpp, LumpBatch): the loops the compiler
// vectorises. This file alone is compiled with -fno-math-errno -fno-trapping-math
// (CMakeLists.txt): sqrt is then one instruction, with no call behind a test, and a selection
// between two computed values a vector blend; neither changes a value.
#include "model/recombination.hpp"

#include "model/dispersion.hpp"

#include <cmath>

namespace lpm {

// finish [2.11-2.15] and the dispersion [2.16-2.18] for cells [0, size): the paper's, or
// (`conservative`) the conservative one on the sigma axes `axes`; `half_spacing` keeps the
// offsets inside their cells
template <int D>
void LumpBatch<D>::finish(const SumsBlock<D>& in, const Outputs& out, const Vec<D>& half_spacing, bool conservative,
                          SigmaAxes axes, BatchCode code) {
    static_assert(SumsBlock<D>::kLanes == kSize, "a batch is a block of sums");
    quasi = conservative ? 2 * D + 1 : 3;
    const BatchBuild build = batch_build(code);
    if (!conservative) return run<Form::paper>(in, out, half_spacing, build);
    if (axes == SigmaAxes::Principal) return run<Form::principal>(in, out, half_spacing, build);
    run<Form::moments>(in, out, half_spacing, build);
    disperse_each(out, axes);
}

template <int D>
template <typename LumpBatch<D>::Form F>
void LumpBatch<D>::run(const SumsBlock<D>& in, const Outputs& out, const Vec<D>& half_spacing, BatchBuild build) {
    switch (build) {
        case BatchBuild::avx512: return cells_avx512<F>(in, out, half_spacing);
        case BatchBuild::avx2: return cells_avx2<F>(in, out, half_spacing);
        default: return cells_baseline<F>(in, out, half_spacing);
    }
}

template <int D>
template <typename LumpBatch<D>::Form F>
LPM_TARGET_AVX512 void LumpBatch<D>::cells_avx512(const SumsBlock<D>& in, const Outputs& out, const Vec<D>& half_spacing) {
    cells<F>(in, out, half_spacing);
}

template <int D>
template <typename LumpBatch<D>::Form F>
LPM_TARGET_AVX2 void LumpBatch<D>::cells_avx2(const SumsBlock<D>& in, const Outputs& out, const Vec<D>& half_spacing) {
    cells<F>(in, out, half_spacing);
}

template <int D>
template <typename LumpBatch<D>::Form F>
void LumpBatch<D>::cells_baseline(const SumsBlock<D>& in, const Outputs& out, const Vec<D>& half_spacing) {
    cells<F>(in, out, half_spacing);
}

// Every value is computed first and then selected (x < 0 ? 0 : x between two computed
// values): an operation in one arm of a ?: would not be done speculatively, which stops the
// vectoriser. A divisor a cell does not need (N = 0, |v-bar| = 0, ...) is replaced by 1, so
// that a host that traps floating-point exceptions sees none from a finite cell.
template <int D>
template <typename LumpBatch<D>::Form F>
LPM_HOT_INLINE void LumpBatch<D>::cells(const SumsBlock<D>& in, const Outputs& to, const Vec<D>& half_spacing) {
    const Outputs out = to;  // (a local: the stores below cannot change its pointers)
    double half[D], below_half[D];  // locals: a load through a pointer in one arm of a ?: is a branch
    for (int a = 0; a < D; ++a) {
        half[a] = half_spacing[a];
        below_half[a] = just_below_positive(half_spacing[a]);  // (h/2 > 0)
    }
    LPM_SIMD
    for (int i = 0; i < size; ++i) {
        const double n = in.count[i];
        out.count[i] = n;
        const double by = n > 0 ? n : 1.0;  // N (a cell without particles is left to the one-cell code)
        double shift[D], reference_square[D], reference_dot[D], trace_terms[D], mean_square_terms[D];
        double finite = n - n;  // x - x: 0 where x is finite, else NaN
        double lane_mean[D];
        LPM_UNROLL
        for (int a = 0; a < D; ++a) {
            shift[a] = in.velocity[a][i] / by;
            out.mean[a][i] = lane_mean[a] = in.reference_velocity[a][i] + shift[a];
            reference_square[a] = in.reference_velocity[a][i] * in.reference_velocity[a][i];
            reference_dot[a] = in.reference_velocity[a][i] * shift[a];
            trace_terms[a] = in.velocity_square[a][a][i];
            mean_square_terms[a] = lane_mean[a] * lane_mean[a];
            finite += lane_mean[a] - lane_mean[a];
        }
        // Sigma = <dv dv^T> - <dv><dv>^T, the diagonal clamped at 0 (std::max(x, 0.0))
        LPM_UNROLL
        for (int a = 0; a < D; ++a)
            LPM_UNROLL
            for (int b = 0; b < D; ++b) {
                double entry = in.velocity_square[a][b][i] / by - shift[a] * shift[b];
                if (a == b) entry = entry < 0.0 ? 0.0 : entry;
                finite += entry - entry;
                out.covariance[a][b][i] = entry;
            }
        // [2.11] |V|^2 = |v_ref|^2 + 2 v_ref . <dv> + <|dv|^2>, at least |v-bar|^2
        const double reference_norm2 = eigen_order_sum<D>(reference_square);
        const double trace = eigen_order_sum<D>(trace_terms);
        const double mean_square = reference_norm2 + 2.0 * eigen_order_sum<D>(reference_dot) + trace / by;
        const double mean_norm2 = eigen_order_sum<D>(mean_square_terms);
        const double reference_speed = std::sqrt(reference_norm2);
        const double spread_speed = std::sqrt(mean_square < mean_norm2 ? mean_norm2 : mean_square);
        const double speed = trace == 0 ? reference_speed : spread_speed;
        finite += speed - speed;
        LPM_UNROLL
        for (int a = 0; a < D; ++a) {
            const double o = in.reference_offset[a][i] + in.offset[a][i] / by;
            const double below = o >= half[a] ? below_half[a] : o;
            const double offset_in_cell = below < -half[a] ? -half[a] : below;
            out.offset[a][i] = offset_in_cell;
            finite += offset_in_cell - offset_in_cell;
        }
        nonfinite[i] = finite;
        if constexpr (F == Form::paper) {
            disperse_paper(out, i, n, speed, mean_norm2);
        } else {  // conservative_dispersion's special case: Sigma = 0, identical points
            double diagonal[D];
            LPM_UNROLL
            for (int a = 0; a < D; ++a) diagonal[a] = out.covariance[a][a][i];
            special[i] = (!(n > 0) | (eigen_order_sum<D>(diagonal) == 0)) ? 1.0 : 0.0;
            if constexpr (F == Form::principal) disperse_conservative(out, i);  // (Form::moments: disperse_each)
        }
    }
}

// paper_dispersion: V = |V| v-bar / |v-bar| [2.13], c_k rescaled to |V| [2.18]
template <int D>
LPM_HOT_INLINE void LumpBatch<D>::disperse_paper(const Outputs& out, int i, double n, double speed, double mean_norm2) {
    const double mean_speed = std::sqrt(mean_norm2);
    const bool odd = !(n > 0) | (speed == 0) | (mean_speed <= 1e-12 * speed);  // (no branch)
    special[i] = odd ? 1.0 : 0.0;
    const double ratio = speed / (odd ? 1.0 : mean_speed);
    double direction[3][D], norm2[3];
    LPM_UNROLL
    for (int a = 0; a < D; ++a) {
        const double sigma = std::sqrt(out.covariance[a][a][i]);  // [2.15]
        out.lump_velocity[a][i] = direction[0][a] = out.mean[a][i] * ratio;
        direction[1][a] = direction[0][a] + sigma;
        direction[2][a] = direction[0][a] - sigma;
    }
    LPM_UNROLL
    for (int k = 0; k < 3; ++k) {
        double squares[D];
        LPM_UNROLL
        for (int a = 0; a < D; ++a) squares[a] = direction[k][a] * direction[k][a];
        norm2[k] = eigen_order_sum<D>(squares);
    }
    const double total = (norm2[0] + norm2[1]) + norm2[2];
    const double divisor = odd ? 1.0 : total;
    LPM_UNROLL
    for (int k = 0; k < 3; ++k) {
        out.fraction[k][i] = norm2[k] / divisor;
        const double length = std::sqrt(norm2[k]);
        const double scale = speed / (norm2[k] > 0 ? length : 1.0);
        LPM_UNROLL
        for (int a = 0; a < D; ++a) {
            const double scaled = direction[k][a] * scale;
            const double c = length == speed ? direction[k][a] : scaled;
            out.quasi_velocity[k][a][i] = norm2[k] > 0 ? c : 0.0;
        }
    }
}

// conservative_dispersion on the principal axes: symmetric_eigen's eigenpairs of Sigma (one Jacobi
// rotation in 2-D, the cyclic Jacobi method in 3-D: model/symmetric_eigen.hpp), then v-bar and
// v-bar +- sqrt((2D+1) lambda_i / 2) e_i, each with weight 1/(2D+1)
template <int D>
LPM_HOT_INLINE void LumpBatch<D>::disperse_conservative(const Outputs& out, int i) {
    double lambda[D], vectors[D][D];  // vectors[e][k]: entry e of vector k
    if constexpr (D == 2)
        jacobi_eigen_2(out.covariance[0][0][i], 0.5 * (out.covariance[0][1][i] + out.covariance[1][0][i]),
                       out.covariance[1][1][i], lambda, vectors);
    else
        jacobi_eigen_3(out.covariance[0][0][i], out.covariance[1][0][i], out.covariance[1][1][i],
                       out.covariance[2][0][i], out.covariance[2][1][i], out.covariance[2][2][i], lambda, vectors);
    constexpr double weight = 1.0 / (2 * D + 1);
    out.fraction[0][i] = weight;
    LPM_UNROLL
    for (int e = 0; e < D; ++e) {
        out.lump_velocity[e][i] = out.quasi_velocity[0][e][i] = out.mean[e][i];
        lambda[e] = lambda[e] < 0.0 ? 0.0 : lambda[e];
    }
    LPM_UNROLL
    for (int k = 0; k < D; ++k) {
        const double step = std::sqrt((2 * D + 1) * lambda[k] / 2.0);
        out.fraction[1 + 2 * k][i] = out.fraction[2 + 2 * k][i] = weight;
        LPM_UNROLL
        for (int e = 0; e < D; ++e) {
            const double along = step * vectors[e][k];
            out.quasi_velocity[1 + 2 * k][e][i] = out.mean[e][i] + along;
            out.quasi_velocity[2 + 2 * k][e][i] = out.mean[e][i] - along;
        }
    }
}

// conservative_dispersion [MODEL §3] itself for each lane the one-cell code does not take, from
// the moments the loop wrote (it reads N, v-bar and Sigma only): the symmetric root has no batch
// form here (its products go in Eigen's order).
template <int D>
void LumpBatch<D>::disperse_each(const Outputs& out, SigmaAxes axes) {
    for (int i = 0; i < size; ++i) {
        if (special[i] != 0 || nonfinite[i] != 0) continue;
        LumpMoments<D> lump;
        lump.count = out.count[i];
        for (int a = 0; a < D; ++a) {
            lump.mean[a] = out.mean[a][i];
            for (int b = 0; b < D; ++b) lump.covariance(a, b) = out.covariance[a][b][i];
        }
        const QuasiParticles<D> points = conservative_dispersion(lump, axes);
        for (int a = 0; a < D; ++a) out.lump_velocity[a][i] = points.lump_velocity[a];
        for (int k = 0; k < points.size; ++k) {
            out.fraction[k][i] = points.fraction[k];
            for (int a = 0; a < D; ++a) out.quasi_velocity[k][a][i] = points.velocity[k][a];
        }
    }
}

template struct LumpBatch<2>;
template struct LumpBatch<3>;

}  // namespace lpm
