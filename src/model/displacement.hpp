// Displacement algorithm [2.10]: the cell a piece lands in and its new centroid offset, for a
// displacement of any length, on one axis [MODEL §2.2].
#pragma once

#include "base/vec.hpp"
#include "model/dispersion.hpp"
#include "model/forces.hpp"

#include <array>
#include <cmath>

namespace lpm {

// floor(x), bit for bit, without the long instruction sequence that std::floor becomes on
// baseline x86-64 (no SSE4.1 round): through the integer conversion where |x| < 2^52; beyond,
// every double is an integer already (and inf, NaN stay themselves).
inline double exact_floor(double x) {
    if (!(std::fabs(x) < 4503599627370496.0)) return x;
    const double truncated = static_cast<double>(static_cast<long long>(x));
    if (truncated == x) return x;  // integral, -0.0 included
    return truncated > x ? truncated - 1.0 : truncated;
}

// [x] = floor(x + 1/2): the nearest integer, ties upward.
inline double nearest_integer(double x) { return exact_floor(x + 0.5); }

struct AxisLanding {
    double shift;   // whole cells moved (exact integer in a double, may be huge)
    double offset;  // ds+ in [-h/2, h/2)
};

// From offset ds in the source cell and displacement s, with spacing h:
//   ds~ = s - [s/h] h;  shift = [s/h] + [(ds + ds~)/h];  ds+ = ds + ds~ - [(ds + ds~)/h] h.
// The formula as written, for a displacement of any length.
LPM_COLD inline AxisLanding displace_axis_general(double ds, double s, double h) {
    const double whole = nearest_integer(s / h);
    const double rest = s - whole * h;  // ds~
    const double moved = ds + rest;
    const double carry = nearest_integer(moved / h);
    AxisLanding landing{whole + carry, moved - carry * h};
    // round-off in s/h can leave ds+ a hair outside the half-open cell: move it across
    const double half = 0.5 * h;
    if (landing.offset >= half) {
        landing.offset -= h;
        landing.shift += 1;
    } else if (landing.offset < -half) {
        landing.offset += h;
        landing.shift -= 1;
    }
    // a jump of more than ~2^52 cells has no offset left to resolve: keep it in the cell
    if (!(landing.offset < half)) landing.offset = std::nextafter(half, 0.0);
    if (!(landing.offset >= -half)) landing.offset = -half;
    return landing;
}

// The margins of displace_axis's common case, in cells (also the kicks' batch's, model/kick_batch.cpp).
constexpr double kNearCentre = 0.49, kPastFace = 0.51, kWithinNext = 0.99;

LPM_HOT_INLINE AxisLanding displace_axis(double ds, double s, double h) {
    // The common step, less than half a cell: [s/h] = 0, so ds~ = s, and the end point ds + s lies
    // within a cell of the source centre: [(ds + s)/h] is -1, 0 or 1 by plain comparison. Margins
    // of 0.01 h keep every quotient that decides it far from 1/2; the result is the same bits as
    // the general formula's (tests/unit_core.cpp compares them).
    const double position = ds + s;
    if (std::fabs(s) < kNearCentre * h) {
        if (std::fabs(position) < kNearCentre * h) return {0.0, position};
        if (position >= kPastFace * h && position < kWithinNext * h) return {1.0, position - h};
        if (position <= -kPastFace * h && position > -kWithinNext * h) return {-1.0, position + h};
    }
    return displace_axis_general(ds, s, h);
}

// collision.transport = collisional [MODEL §3]: a particle whose velocity persists for a mean time
// 1/omega_D (Ornstein-Uhlenbeck) strays from the lump's mean path by the root-mean-square distance
// sigma sqrt(2 (x - 1 + e^-x)) / omega_D over the step, x = omega_D dt, where a ballistic one goes
// sigma dt: the factor on each quasi-particle's departure from the mean displacement is
// sqrt(2 (x - 1 + e^-x)) / x (1 at x = 0, sqrt(2/x) for x >> 1).
inline double collisional_spread_scale(double x) {
    if (!(x > 0)) return 1.0;
    if (x < 1e-2) {  // the series of 2 (x - 1 + e^-x) / x^2, free of the cancellation
        return std::sqrt(1.0 - x / 3.0 + x * x / 12.0 - x * x * x / 60.0 + x * x * x * x / 360.0);
    }
    return std::sqrt(2.0 * (x + std::expm1(-x))) / x;
}

// collision.transport = collisional: every quasi-particle's displacement drawn towards the
// cell's mean displacement (the fraction-weighted mean, which the contraction keeps, so the
// lump's centroid moves as before) by `scale`; the velocities stay.
template <int D>
LPM_COLD void contract_spread(const QuasiParticles<D>& quasi, double scale, std::array<Kick<D>, QuasiParticles<D>::kMax>& kicks) {
    Vec<D> mean = Vec<D>::Zero();
    double total = 0;
    for (int k = 0; k < quasi.size; ++k) {
        if (!(quasi.fraction[k] > 0)) continue;
        mean += quasi.fraction[k] * kicks[k].displacement;
        total += quasi.fraction[k];
    }
    mean /= total;
    for (int k = 0; k < quasi.size; ++k)
        if (quasi.fraction[k] > 0) kicks[k].displacement = mean + scale * (kicks[k].displacement - mean);
}

}  // namespace lpm
