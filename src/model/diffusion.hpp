// Diffusion [MODEL §5]: symmetric spreading of a displaced piece over whole-cell shifts, per axis,
// with weights w_j >= 0, sum w_j = 1 and sum w_j (j dx)^2 = 2 D_B dt exactly: the three-point
// stencil (w, 1 - 2w, w) with w = D_B dt / dx^2 where w <= 1/2, otherwise a sampled Gaussian
// that fills every cell of its range, corrected to the exact variance.
#pragma once

#include <algorithm>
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

}  // namespace lpm
