// The kinetic collisions of a batch of cells (model/collision_batch.hpp): the loops the compiler
// vectorises. Compiled, like model/kick_batch.cpp, with -fno-math-errno -fno-trapping-math
// (CMakeLists.txt): sqrt is one instruction and a selection a vector blend; no value changes.
#include "model/collision_batch.hpp"

#include "model/collisions.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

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

// g0_a (scale 1) or g0_b (0.6) [3.5-3.6] for each phi: radial_distribution's clamps, then
// cube_root's operations with its two integer steps done in doubles, which the AVX2 build has in
// vectors: the exponent's division by 3 (truncated, exact for an integer below 2^52 over 3) and
// the power 2^(xe/3) built from its bits. Marks in `odd` the lanes whose root argument is zero,
// subnormal or not finite (cube_root's branches), which the caller redoes one by one.
LPM_HOT_INLINE void root_radial_cells(const double* phi, int n, double max_packing, double scale, double* g,
                                      double* odd) {
    constexpr double kTwo52 = 0x1p52;
    constexpr std::uint64_t kTwo52Bits = 0x4330000000000000u;  // the bits of 2^52
    const double cap = (1.0 - 1e-6) * max_packing;
    LPM_SIMD
    for (int i = 0; i < n; ++i) {
        const double positive = phi[i] < 0.0 ? 0.0 : phi[i];  // std::max(phi, 0.0)
        const double p = cap < positive ? cap : positive;      // std::min(phi, cap)
        const double x = p / max_packing;
        std::uint64_t bits;
        std::memcpy(&bits, &x, sizeof bits);
        const std::uint64_t biased = (bits >> 52) & 0x7ff;  // (x >= 0 but for -0, NaN: odd)
        odd[i] = ((biased == 0) | (biased == 0x7ff) | (bits >> 63 != 0)) ? 1.0 : 0.0;
        // frexp: x = xm 2^xe, xm in [0.5, 1); xe as a double from biased's bits
        const std::uint64_t biased_bits = biased | kTwo52Bits;
        double biased_value;
        std::memcpy(&biased_value, &biased_bits, sizeof biased_value);
        const double xe = (biased_value - kTwo52) - 1022.0;
        const std::uint64_t mantissa_bits = (bits & ((std::uint64_t{1} << 52) - 1)) | (std::uint64_t{1022} << 52);
        double xm;
        std::memcpy(&xm, &mantissa_bits, sizeof xm);
        const double third = std::trunc(xe / 3.0);  // xe / 3 in C++'s integer division
        const double rest = xe - 3.0 * third;       // xe % 3, in [-2, 2]
        const double factor = rest == -2.0   ? 1.0 / kCubeRootOf4
                              : rest == -1.0 ? 1.0 / kCubeRootOf2
                              : rest == 0.0  ? 1.0
                              : rest == 1.0  ? kCubeRootOf2
                                             : kCubeRootOf4;
        const double ym = cube_root_of_mantissa(xm, factor);
        // ldexp(ym, xe / 3): the biased exponent 1023 + xe / 3 (in [683, 1364] for a normal x) read from
        // the bits of 2^52 + it, then shifted into place
        const double biased_power = (1023.0 + third) + kTwo52;
        std::uint64_t power_bits;
        std::memcpy(&power_bits, &biased_power, sizeof power_bits);
        power_bits = (power_bits - kTwo52Bits) << 52;
        double power;
        std::memcpy(&power, &power_bits, sizeof power);
        const double root = ym * power;
        const double radial = 1.0 / (1.0 - root);  // [3.5]
        g[i] = scale == 1.0 ? radial : scale * radial;  // [3.6]
    }
}

LPM_TARGET_AVX512 void root_radial_avx512(const double* phi, int n, double max_packing, double scale, double* g,
                                          double* odd) {
    root_radial_cells(phi, n, max_packing, scale, g, odd);
}
LPM_TARGET_AVX2 void root_radial_avx2(const double* phi, int n, double max_packing, double scale, double* g,
                                      double* odd) {
    root_radial_cells(phi, n, max_packing, scale, g, odd);
}
void root_radial_baseline(const double* phi, int n, double max_packing, double scale, double* g, double* odd) {
    root_radial_cells(phi, n, max_packing, scale, g, odd);
}

}  // namespace

void radial_distribution_batch(Radial radial, const double* phi, int n, double max_packing, double* g,
                               BatchCode code) {
    if (radial != Radial::A && radial != Radial::B) {
        for (int i = 0; i < n; ++i) g[i] = radial_distribution(radial, phi[i], max_packing);
        return;
    }
    const double scale = radial == Radial::A ? 1.0 : 0.6;
    for (int begin = 0; begin < n; begin += 64) {
        const int size = n - begin < 64 ? n - begin : 64;
        double odd[64];
        switch (batch_build(code)) {
            case BatchBuild::avx512: root_radial_avx512(phi + begin, size, max_packing, scale, g + begin, odd); break;
            case BatchBuild::avx2: root_radial_avx2(phi + begin, size, max_packing, scale, g + begin, odd); break;
            default: root_radial_baseline(phi + begin, size, max_packing, scale, g + begin, odd);
        }
        for (int i = 0; i < size; ++i)
            if (odd[i] != 0) g[begin + i] = radial_distribution(radial, phi[begin + i], max_packing);
    }
}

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
