// The kinetic collisions of a batch of cells (model/collision_batch.hpp): the loops the compiler
// vectorises. Compiled, like model/kick_batch.cpp, with -fno-math-errno -fno-trapping-math
// (CMakeLists.txt): sqrt is one instruction and a selection a vector blend; no value changes.
#include "model/collision_batch.hpp"

#include "model/collisions.hpp"

#include <algorithm>

namespace lpm {

namespace {

// Every value is computed for every cell and then selected: kinetic_collisions' early returns
// (no particles, no quasi-particle with a positive fraction, theta not positive, a factor of 1)
// keep the cell's velocities and give W_c = N_c = 0.
template <int D>
LPM_HOT_INLINE void kinetic_cells(KickBatch<D>& b, const double* radial, const KineticCollisionParameters& p,
                                  double* work, double* colliding) {
    constexpr int kSize = KickBatch<D>::kSize;
    const int size = b.size, quasi = b.quasi;
    double found[kSize], reference[D][kSize], mean[D][kSize], theta[kSize], factor[kSize], applies[kSize];
    LPM_SIMD
    for (int i = 0; i < size; ++i) {
        found[i] = 0;
        LPM_UNROLL
        for (int a = 0; a < D; ++a) reference[a][i] = 0;
    }
    // c-bar is summed about the first quasi-particle with a positive fraction
    for (int k = 0; k < quasi; ++k) {
        LPM_SIMD
        for (int i = 0; i < size; ++i) {
            const bool first = (found[i] == 0) & (b.fraction[k][i] > 0);
            LPM_UNROLL
            for (int a = 0; a < D; ++a) reference[a][i] = first ? b.velocity[k][a][i] : reference[a][i];
            found[i] = first ? 1.0 : found[i];
        }
    }
    LPM_SIMD
    for (int i = 0; i < size; ++i) {
        theta[i] = 0;
        LPM_UNROLL
        for (int a = 0; a < D; ++a) mean[a][i] = reference[a][i];
    }
    for (int k = 0; k < quasi; ++k) {  // c-bar = c_first + sum q_k (c_k - c_first)
        LPM_SIMD
        for (int i = 0; i < size; ++i) {
            LPM_UNROLL
            for (int a = 0; a < D; ++a) mean[a][i] += b.fraction[k][i] * (b.velocity[k][a][i] - reference[a][i]);
        }
    }
    for (int k = 0; k < quasi; ++k) {  // D theta = sum q_k |c_k - c-bar|^2
        LPM_SIMD
        for (int i = 0; i < size; ++i) {
            double square[D];
            LPM_UNROLL
            for (int a = 0; a < D; ++a) {
                const double deviation = b.velocity[k][a][i] - mean[a][i];
                square[a] = deviation * deviation;
            }
            theta[i] += b.fraction[k][i] * eigen_order_sum<D>(square);
        }
    }
    LPM_SIMD
    for (int i = 0; i < size; ++i) {
        const double count = b.count[i];
        const double t = theta[i] / D;
        const double omega = enskog_frequency<D>(count / p.cell_volume, p.diameter, radial[i], t);
        const double zeta = cooling_rate<D>(p.mean_loss, omega);
        const double f = 1.0 / (1.0 + 0.5 * zeta * p.dt);
        // (& and not &&: a branch stops the vectoriser)
        const bool collides = (count > 0) & (found[i] != 0) & (t > 0) & (f != 1.0);
        const double t_after = t * f * f;
        factor[i] = f;
        applies[i] = collides ? 1.0 : 0.0;
        colliding[i] = collides ? count * omega * p.dt : 0.0;
        work[i] = collides ? std::min(-0.5 * D * count * p.particle_mass * (t - t_after), 0.0) : 0.0;
    }
    for (int k = 0; k < quasi; ++k) {  // c_k <- c-bar + factor (c_k - c-bar)
        LPM_SIMD
        for (int i = 0; i < size; ++i) {
            LPM_UNROLL
            for (int a = 0; a < D; ++a) {
                const double c = b.velocity[k][a][i];
                const double contracted = mean[a][i] + factor[i] * (c - mean[a][i]);
                b.velocity[k][a][i] = applies[i] != 0 ? contracted : c;
            }
        }
    }
}

template <int D>
LPM_TARGET_AVX512 void kinetic_cells_avx512(KickBatch<D>& b, const double* radial, const KineticCollisionParameters& p,
                                            double* work, double* colliding) {
    kinetic_cells<D>(b, radial, p, work, colliding);
}

template <int D>
LPM_TARGET_AVX2 void kinetic_cells_avx2(KickBatch<D>& b, const double* radial, const KineticCollisionParameters& p,
                                        double* work, double* colliding) {
    kinetic_cells<D>(b, radial, p, work, colliding);
}

template <int D>
void kinetic_cells_baseline(KickBatch<D>& b, const double* radial, const KineticCollisionParameters& p, double* work,
                            double* colliding) {
    kinetic_cells<D>(b, radial, p, work, colliding);
}

}  // namespace

template <int D>
void collide_kinetic_batch(KickBatch<D>& batch, const double* radial, const KineticCollisionParameters& parameters,
                           double* work, double* colliding, BatchCode code) {
    switch (batch_build(code)) {
        case BatchBuild::avx512: return kinetic_cells_avx512<D>(batch, radial, parameters, work, colliding);
        case BatchBuild::avx2: return kinetic_cells_avx2<D>(batch, radial, parameters, work, colliding);
        default: return kinetic_cells_baseline<D>(batch, radial, parameters, work, colliding);
    }
}

template void collide_kinetic_batch<2>(KickBatch<2>&, const double*, const KineticCollisionParameters&, double*,
                                       double*, BatchCode);
template void collide_kinetic_batch<3>(KickBatch<3>&, const double*, const KineticCollisionParameters&, double*,
                                       double*, BatchCode);

}  // namespace lpm
