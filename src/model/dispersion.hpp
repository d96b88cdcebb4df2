// Dispersion: the quasi-particles a lump carries into the next step [2.16-2.18], [MODEL §3].
#pragma once

#include "model/recombination.hpp"
#include "model/symmetric_eigen.hpp"
#include "scene/config.hpp"
#include "base/vec.hpp"

#include <array>
#include <cmath>
#include <utility>

namespace lpm {

// Up to 2D+1 quasi-particles (plus the two post-collision ones of the paper's procedure).
template <int D>
struct QuasiParticles {
    static constexpr int kMax = 2 * D + 3;
    int size = 0;
    std::array<double, kMax> fraction{};  // q_k, sum 1
    std::array<Vec<D>, kMax> velocity;    // c_k
    Vec<D> lump_velocity = Vec<D>::Zero();  // V [2.13] (paper) or v-bar (conservative)

    QuasiParticles() {
        for (auto& c : velocity) c.setZero();  // Eigen leaves its vectors uninitialised
    }
};

// `paper`: c0 = V, c1 = V + sigma, c2 = V - sigma [2.16], fractions q_k = |c_k|^2 / sum |c_j|^2
// (A1) [2.17], then every c_k rescaled to |V| [2.18]: the cell's kinetic energy is kept.
template <int D>
LPM_HOT_INLINE QuasiParticles<D> paper_dispersion(const LumpMoments<D>& lump) {
    QuasiParticles<D> quasi;
    quasi.size = 3;
    const double speed = lump.rms_speed;
    const Vec<D> sigma = lump.covariance.diagonal().cwiseSqrt();  // [2.15], >= 0
    if (!(lump.count > 0)) {  // empty cell: everything 0
        return quasi;
    }
    if (speed == 0) {  // all velocities zero: three resting quasi-particles
        quasi.fraction = {1.0 / 3, 1.0 / 3, 1.0 / 3};
        return quasi;
    }
    const double mean_speed = lump.mean.norm();
    if (mean_speed <= 1e-12 * speed) {
        // v-bar ~ 0 with |V| > 0: no direction for V; V := 0 and the energy goes to c1, c2.
        const double sigma_norm = sigma.norm();
        Vec<D> direction = Vec<D>::Zero();
        if (sigma_norm > 0) direction = sigma / sigma_norm;
        else direction[0] = 1;  // no spread measurable either: any axis keeps the energy
        quasi.fraction[0] = 0;
        quasi.fraction[1] = quasi.fraction[2] = 0.5;
        quasi.velocity[1] = speed * direction;
        quasi.velocity[2] = -speed * direction;
        return quasi;
    }
    // V = |V| v-bar / |v-bar| [2.13]; the ratio first, so identical pieces give V = v exactly.
    const Vec<D> lump_velocity = lump.mean * (speed / mean_speed);
    quasi.lump_velocity = lump_velocity;
    const std::array<Vec<D>, 3> direction{lump_velocity, lump_velocity + sigma, lump_velocity - sigma};
    double total = 0;
    std::array<double, 3> norm2{};
    for (int k = 0; k < 3; ++k) total += norm2[k] = direction[k].squaredNorm();
    for (int k = 0; k < 3; ++k) {
        quasi.fraction[k] = norm2[k] / total;  // |c_k| = 0 gives q_k = 0, the others renormalised
        if (norm2[k] > 0) {
            const double length = std::sqrt(norm2[k]);
            quasi.velocity[k] = length == speed ? direction[k] : direction[k] * (speed / length);
        }
    }
    return quasi;
}

// `conservative`: 2D+1 sigma points with equal weights that keep mass, momentum, kinetic energy
// and the full velocity covariance: c0 = v-bar, v-bar +- sqrt((2D+1)/2) a_i for the columns a_i of
// a square root A A^T = Sigma. `principal`: a_i = sqrt(lambda_i) e_i (the eigenpairs of Sigma);
// `symmetric`: A = Sigma^(1/2), the symmetric root, which is continuous in Sigma where the
// eigenvectors are not (a nearly isotropic Sigma has almost arbitrary ones, the root's columns lie
// near the lattice axes), docs/model.md §3.
template <int D>
QuasiParticles<D> conservative_dispersion(const LumpMoments<D>& lump, SigmaAxes axes = SigmaAxes::Principal) {
    QuasiParticles<D> quasi;
    quasi.size = 2 * D + 1;
    if (!(lump.count > 0)) return quasi;
    const double weight = 1.0 / (2 * D + 1);
    quasi.lump_velocity = lump.mean;
    for (int k = 0; k < quasi.size; ++k) {
        quasi.fraction[k] = weight;
        quasi.velocity[k] = lump.mean;
    }
    if (lump.covariance.diagonal().sum() == 0) return quasi;  // sigma = 0: identical points
    Vec<D> lambda;  // >= 0: a rank-deficient Sigma can give a slightly negative eigenvalue
    Mat<D> vectors;
    symmetric_eigen<D>(lump.covariance, lambda, vectors);
    for (int i = 0; i < D; ++i) lambda[i] = std::max(lambda[i], 0.0);
    Mat<D> steps;  // column i: the offset of the pair of points i
    if (axes == SigmaAxes::Symmetric)
        steps = std::sqrt((2 * D + 1) / 2.0) * (vectors * lambda.cwiseSqrt().asDiagonal() * vectors.transpose());
    else
        for (int i = 0; i < D; ++i) steps.col(i) = std::sqrt((2 * D + 1) * lambda[i] / 2.0) * vectors.col(i);
    for (int i = 0; i < D; ++i) {
        quasi.velocity[1 + 2 * i] = lump.mean + steps.col(i);
        quasi.velocity[2 + 2 * i] = lump.mean - steps.col(i);
    }
    return quasi;
}

// The quasi-particles of a lump under the scene's dispersion reading.
template <int D>
LPM_HOT_INLINE QuasiParticles<D> disperse(Dispersion dispersion, SigmaAxes axes, const LumpMoments<D>& lump) {
    return dispersion == Dispersion::Conservative ? conservative_dispersion(lump, axes) : paper_dispersion(lump);
}

}  // namespace lpm
