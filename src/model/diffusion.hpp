// Diffusion [MODEL §5]: symmetric spreading over whole-cell shifts, one axis at a time, with
// weights w_j >= 0, sum w_j = 1 and sum w_j (j dx)^2 = 2 D_B dt exactly: the three-point
// stencil (w, 1 - 2w, w) with w = D_B dt / dx^2 where w <= 1/2, otherwise a sampled Gaussian
// that fills every cell of its range, corrected to the exact variance. Also the whole-cell walk
// along one axis that says where a shift ends (docs/diffusion.md), and the mirror of a cell's
// sums that a wall or solid face applies; the passes over cells are engine/diffusion_passes.hpp.
#pragma once

#include "model/recombination.hpp"
#include "scene/config.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

namespace lpm {

struct DiffusionStencil {
    int reach = 0;                // K: shifts j = -K..K
    std::vector<double> weight;   // w_{-K..K}, symmetric

    double at(int j) const { return weight[static_cast<std::size_t>(j + reach)]; }
};

// `variance` is 2 D_B dt / dx^2, the variance to add in units of cells squared.
inline DiffusionStencil diffusion_stencil(double variance) {
    DiffusionStencil stencil;
    if (!(variance > 0)) {
        stencil.weight = {1.0};
        return stencil;
    }
    const double w = 0.5 * variance;  // D_B dt / dx^2
    if (w <= 0.5) {
        stencil.reach = 1;
        stencil.weight = {w, 1.0 - 2.0 * w, w};
        return stencil;
    }
    // sampled Gaussian out to 5 standard deviations (at least 2 cells)
    const double sigma = std::sqrt(variance);
    const int reach = std::max(2, static_cast<int>(std::ceil(5.0 * sigma)));
    stencil.reach = reach;
    stencil.weight.assign(static_cast<std::size_t>(2 * reach + 1), 0.0);
    double total = 0;
    for (int j = -reach; j <= reach; ++j) total += stencil.weight[j + reach] = std::exp(-0.5 * j * j / variance);
    double sampled = 0;  // its variance, normalised
    for (int j = -reach; j <= reach; ++j) {
        stencil.weight[j + reach] /= total;
        sampled += stencil.weight[j + reach] * j * j;
    }
    // mix with the centre (too wide) or with the two ends (too narrow) to hit the variance exactly
    const double k2 = static_cast<double>(reach) * reach;
    if (sampled > variance) {
        const double keep = variance / sampled;
        for (double& x : stencil.weight) x *= keep;
        stencil.weight[reach] += 1.0 - keep;
    } else if (sampled < variance) {
        const double keep = (k2 - variance) / (k2 - sampled);
        for (double& x : stencil.weight) x *= keep;
        stencil.weight.front() += 0.5 * (1.0 - keep);
        stencil.weight.back() += 0.5 * (1.0 - keep);
    }
    return stencil;
}

// A whole-cell walk along one axis [MODEL §6]: each step moves one cell in `direction`; a wall or
// a solid cell ahead mirrors it at the face (the walk stays in its cell and turns, as a position
// mirrored at that face lands in it), a periodic side wraps, an open side ends it (`out`). The
// rule is reversible, so the walk from a target gives the sources that reach it (docs/diffusion.md).
struct AxisWalk {
    long x;                // the cell along the axis
    int direction;         // -1 or +1
    int reflections = 0;   // faces it was mirrored at
    bool out = false;      // it left through an open side
    int exit_end = 0;      // which: 0 lower, 1 upper

    // `solid(x)`: cell x of this line is solid.
    template <class Solid>
    void step(long n, const std::array<Side, 2>& side, Solid&& solid) {
        long next = x + direction;
        bool blocked = false;
        if (next < 0 || next >= n) {
            const int end = next >= n ? 1 : 0;
            if (side[end] == Side::Open) {
                out = true;
                exit_end = end;
                return;
            }
            if (side[end] == Side::Periodic) next = end ? 0 : n - 1;
            else blocked = true;
        }
        if (blocked || solid(next)) {
            direction = -direction;
            ++reflections;
        } else {
            x = next;
        }
    }
};

// A cell's sums after `reflections` mirrors at faces across `axis`: the offsets' component
// reversed once per mirror, the velocities' times -r (the wall rule of model/boundaries.hpp).
template <int D>
void mirror(PieceSums<D>& sums, int axis, int reflections, double restitution) {
    const double position = reflections % 2 ? -1.0 : 1.0;
    const double velocity = position * std::pow(restitution, reflections);
    sums.reference_offset[axis] *= position;
    sums.offset[axis] *= position;
    sums.reference_velocity[axis] *= velocity;
    sums.velocity[axis] *= velocity;
    sums.velocity_square.row(axis) *= velocity;
    sums.velocity_square.col(axis) *= velocity;
}

// The stencil of an axis of spacing dx: variance 2 D_B dt / dx^2, in cells squared [MODEL §5].
inline DiffusionStencil axis_stencil(const Config& config, double spacing) {
    return diffusion_stencil(2.0 * config.diffusion_coefficient * config.dt / (spacing * spacing));
}

}  // namespace lpm
