// Collisions [3.1-3.19], [MODEL §4]: radial distribution functions, Walton's impulse, the paper's
// split of a lump into colliding quasi-particles (§4.1) and the kinetic moment form (§4.2).
// Binary collisions of spheres, angular velocity neglected.
#pragma once

#include "scene/config.hpp"
#include "model/dispersion.hpp"
#include "base/vec.hpp"

#include <algorithm>
#include <cmath>

namespace lpm {

// Radial distribution function at contact, evaluated at a clamped phi so that it is finite and
// positive for any phi, overpacked cells included [3.5-3.7].
inline double radial_distribution(Radial radial, double phi, double max_packing) {
    phi = std::max(phi, 0.0);
    switch (radial) {
        case Radial::A:
        case Radial::B: {
            const double p = std::min(phi, (1.0 - 1e-6) * max_packing);
            const double g = 1.0 / (1.0 - std::cbrt(p / max_packing));  // [3.5]
            return radial == Radial::A ? g : 0.6 * g;                   // [3.6]
        }
        case Radial::C: {  // [3.7] as printed: 1 + 4 phi g0,Ma-Ahmadi (a compressibility factor)
            const double p = std::min(phi, (1.0 - 1e-6) * max_packing);
            const double r = p / max_packing;
            return 1.0 + 4.0 * p * (1.0 + 2.5 * p + 4.5904 * p * p + 4.515439 * p * p * p) /
                             std::pow(1.0 - r * r * r, 0.67802);
        }
        case Radial::H: {  // Henderson, hard disks: (1 - 7 phi/16) / (1 - phi)^2
            const double p = std::min(phi, 1.0 - 1e-6);
            return (1.0 - 7.0 * p / 16.0) / ((1.0 - p) * (1.0 - p));
        }
    }
    return 1.0;
}

// The restitution law of one binary impact, with what follows from it once.
struct CollisionLaw {
    double restitution = 0.8;             // e
    double tangential_restitution = 0.1;  // beta
    double friction = 0.1;                // mu_c
    double critical_tangent = 0;          // tan gamma_0 = 7 mu_c (1 + e) / (2 (1 + beta)) [3.14]
    double mean_loss = 0;                 // lambda-bar: Walton's loss averaged over impact parameter

    CollisionLaw() = default;
    CollisionLaw(double e, double beta, double mu);
};

// lambda-bar in 2-D, sin(gamma) uniform on [-1, 1] [MODEL §4.1 step 4].
inline double mean_walton_loss_2d(double e, double beta, double mu) {
    const double t = 7.0 * mu * (1.0 + e) / (2.0 * (1.0 + beta));
    const double s0 = t / std::sqrt(1.0 + t * t);
    const double a = mu * (1.0 + e), b = (5.0 - 2.0 * beta) / 7.0;
    const double s3 = s0 * s0 * s0;
    return 1.0 - 2.0 * e * e / 3.0 - b * b * s3 / 3.0 - (1.0 - s3) / 3.0 +
           (2.0 * a / 3.0) * std::pow(1.0 - s0 * s0, 1.5) - a * a * ((1.0 - s0) - (1.0 - s3) / 3.0);
}

inline CollisionLaw::CollisionLaw(double e, double beta, double mu)
    : restitution(e), tangential_restitution(beta), friction(mu),
      critical_tangent(7.0 * mu * (1.0 + e) / (2.0 * (1.0 + beta))),
      mean_loss(std::min(std::max(mean_walton_loss_2d(e, beta, mu), 0.0), 1.0)) {}

// Walton's impulse on particle 1 for relative velocity g = v1 - v2 and unit normal n (A4, A7):
// sliding J = -(m/2)(1+e) g_n - (m/2) mu (1+e) |g.n| t, sticking J = -(m/2)(1+e) g_n - (m/7)(1+beta) g_t.
// Even in n, applied whatever the sign of g.n; g = 0 gives J = 0.
template <int D>
Vec<D> walton_impulse(const Vec<D>& g, const Vec<D>& n, double mass, const CollisionLaw& law) {
    const double e = law.restitution;
    const double gn = g.dot(n);
    const Vec<D> normal_part = gn * n;
    const Vec<D> tangential = g - normal_part;
    const double gt = tangential.norm();
    Vec<D> impulse = -(0.5 * mass) * (1.0 + e) * normal_part;
    if (gt > 0) {
        // gamma > gamma_0  <=>  |g_t| > tan(gamma_0) |g.n|  [3.14]
        if (gt > law.critical_tangent * std::fabs(gn))
            impulse -= (0.5 * mass) * law.friction * (1.0 + e) * std::fabs(gn) * (tangential / gt);  // [3.15, 3.17]
        else
            impulse -= (mass / 7.0) * (1.0 + law.tangential_restitution) * tangential;  // [3.18]
    }
    return impulse;
}

template <int D>
struct Pair {
    Vec<D> first;
    Vec<D> second;
};

// Post-collision velocities c6 = c1 + J/m, c7 = c2 - J/m [3.10] with the impact normal n; a
// vanishing normal falls back to head-on, n = g/|g|.
template <int D>
Pair<D> collide_with_normal(const Vec<D>& c1, const Vec<D>& c2, const Vec<D>& normal, const CollisionLaw& law) {
    const Vec<D> g = c1 - c2;  // [3.9]
    const double length = normal.norm();
    const double speed = g.norm();
    if (speed == 0) return {c1, c2};
    const Vec<D> n = length > 0 ? Vec<D>(normal / length) : Vec<D>(g / speed);
    const Vec<D> dv = walton_impulse<D>(g, n, 1.0, law);  // J/m
    return {c1 + dv, c2 - dv};
}

// `averaged` normal (A5): the pair keeps its mean and loses exactly the fraction lambda-bar of
// its relative energy: c6,7 = c-bar -+ (1/2) sqrt(1 - lambda-bar) g.
template <int D>
Pair<D> collide_averaged(const Vec<D>& c1, const Vec<D>& c2, const CollisionLaw& law) {
    const Vec<D> mean = 0.5 * (c1 + c2);
    const Vec<D> half = 0.5 * std::sqrt(1.0 - law.mean_loss) * (c1 - c2);
    return {mean - half, mean + half};
}

// Per-cell inputs of the collision stage.
template <int D>
struct CollisionCell {
    double count;        // N
    double density;      // n = N / cell volume
    double radial;       // g0 at the cell's phi
    Vec<D> normal_hint;  // [3.19] from the recombination (zero: none)
    const Mat<D>* covariance;  // Sigma from the recombination (paper procedure's theta, [3.11])
};

struct CollisionOutcome {
    double colliding = 0;  // N_c, colliding particles in the cell during the step (as applied)
    double work = 0;       // W_c <= 0, J (as collision_work.accounting says)
};

// 2-D Enskog collision frequency per particle, omega = 2 sqrt(pi) n d g0 sqrt(theta).
inline double enskog_frequency_2d(double density, double diameter, double radial, double theta) {
    return 2.0 * std::sqrt(M_PI) * density * diameter * radial * std::sqrt(theta);
}

// The paper's procedure [MODEL §4.1] on the cell's quasi-particles (c0, c1, c2 in slots 0-2;
// c6, c7 written to slots 3, 4).
template <int D>
CollisionOutcome paper_collisions(QuasiParticles<D>& quasi, const CollisionCell<D>& cell, const Config& config,
                                  const CollisionLaw& law, double cell_volume) {
    static_assert(D == 2, "the 3-D collision rate [3.8] is not written yet");
    CollisionOutcome outcome;
    const double theta = cell.covariance->trace() / D;  // (sigma_x^2 + sigma_y^2) / 2 [3.11]
    if (!(theta > 0) || !(cell.count > 0)) return outcome;
    const double n2 = cell.density * cell.density;
    const double d = config.diameter;
    double rate;  // colliding particles per unit volume and time
    if (config.collision_rate == CollisionRate::Paper)
        rate = 2.0 * n2 * d * d * cell.radial * std::sqrt(2.0 * M_PI * (2.0 * theta));  // [3.12]
    else
        rate = 2.0 * std::sqrt(M_PI) * n2 * d * cell.radial * std::sqrt(theta);  // 2-D Enskog (A2)
    const double predicted = rate * cell_volume * config.dt;  // [3.13]
    const double colliding = std::min(predicted, cell.count);  // A3: the state takes at most N
    if (!(colliding > 0)) return outcome;
    // split: q_k N_c particles out of each quasi-particle, N_c/2 each into the pair (c1, c2)
    const double kept = (cell.count - colliding) / cell.count;
    for (int k = 0; k < 3; ++k) quasi.fraction[k] *= kept;
    const Vec<D> c1 = quasi.velocity[1], c2 = quasi.velocity[2];
    const Pair<D> after = config.impact_normal == ImpactNormal::Paper
                              ? collide_with_normal<D>(c1, c2, cell.normal_hint, law)
                              : collide_averaged<D>(c1, c2, law);
    const double half = 0.5 * colliding / cell.count;
    quasi.fraction[3] = quasi.fraction[4] = half;
    quasi.velocity[3] = after.first;
    quasi.velocity[4] = after.second;
    quasi.size = 5;
    const double lost = after.first.squaredNorm() + after.second.squaredNorm() - c1.squaredNorm() - c2.squaredNorm();
    outcome.colliding = colliding;
    // [4.6] W_c: the energy the pairs lost (`applied`), or the paper's bookkeeping with N_c as
    // the rate predicts (`estimate`: may exceed what the cell holds; the state is the same)
    const double pairs = config.collision_work_accounting == CollisionWorkAccounting::Estimate ? predicted : colliding;
    outcome.work = std::min(0.5 * config.particle_mass * 0.5 * pairs * lost, 0.0);
    return outcome;
}

// The kinetic moment form [MODEL §4.2]: deviations about c-bar contracted so that theta follows
// Haff's law exactly over the step, theta+ = theta / (1 + zeta dt / 2)^2.
template <int D>
CollisionOutcome kinetic_collisions(QuasiParticles<D>& quasi, const CollisionCell<D>& cell, const Config& config,
                                    const CollisionLaw& law) {
    static_assert(D == 2, "the 3-D Enskog frequency and mean loss are not written yet");
    CollisionOutcome outcome;
    if (!(cell.count > 0)) return outcome;
    // c-bar = sum q_k c_k, summed about the first quasi-particle so that identical ones give
    // theta = 0 exactly (and a collision-free cell stays bit-identical)
    int first = 0;
    while (first < quasi.size && !(quasi.fraction[first] > 0)) ++first;
    if (first == quasi.size) return outcome;
    const Vec<D> reference = quasi.velocity[first];
    Vec<D> mean = reference;
    for (int k = 0; k < quasi.size; ++k) mean += quasi.fraction[k] * (quasi.velocity[k] - reference);
    double theta = 0;
    for (int k = 0; k < quasi.size; ++k) theta += quasi.fraction[k] * (quasi.velocity[k] - mean).squaredNorm();
    theta /= D;
    if (!(theta > 0)) return outcome;
    const double omega = enskog_frequency_2d(cell.density, config.diameter, cell.radial, theta);
    const double zeta = 0.75 * law.mean_loss * omega;  // (D+1)/(2D) lambda-bar omega
    const double factor = 1.0 / (1.0 + 0.5 * zeta * config.dt);
    if (factor == 1.0) return outcome;
    for (int k = 0; k < quasi.size; ++k) quasi.velocity[k] = mean + factor * (quasi.velocity[k] - mean);
    const double theta_after = theta * factor * factor;
    outcome.colliding = cell.count * omega * config.dt;  // each collision involves two particles
    outcome.work = std::min(-0.5 * D * cell.count * config.particle_mass * (theta - theta_after), 0.0);
    return outcome;
}

}  // namespace lpm
