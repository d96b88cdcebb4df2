// Collisions [3.1-3.19], [docs/model.md §4]: the paper's split of a lump into colliding
// quasi-particles (§4.1) and the kinetic moment form (§4.2), in 2-D and 3-D. The law of one impact
// (radial functions, Walton's impulse, its mean loss) is in model/collision_law.hpp.
#pragma once

#include "scene/config.hpp"
#include "model/collision_law.hpp"
#include "model/dispersion.hpp"
#include "base/vec.hpp"

#include <algorithm>
#include <cmath>

namespace lpm {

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

// 2-D Enskog collision frequency per particle, omega = 2 sqrt(pi) n d g0 sqrt(theta): n g0 times
// the cross-section 2d times the mean relative speed sqrt(pi theta), n per unit area.
inline double enskog_frequency_2d(double density, double diameter, double radial, double theta) {
    return 2.0 * std::sqrt(M_PI) * density * diameter * radial * std::sqrt(theta);
}

// 3-D Enskog collision frequency per particle, omega = 4 sqrt(pi) n d^2 g0 sqrt(theta): n g0 times
// the cross-section pi d^2 times the mean relative speed 4 sqrt(theta/pi), n per unit volume.
inline double enskog_frequency_3d(double density, double diameter, double radial, double theta) {
    return 4.0 * std::sqrt(M_PI) * density * diameter * diameter * radial * std::sqrt(theta);
}

template <int D>
double enskog_frequency(double density, double diameter, double radial, double theta) {
    static_assert(D == 2 || D == 3, "collisions are written for a 2-D or 3-D gas");
    return D == 2 ? enskog_frequency_2d(density, diameter, radial, theta)
                  : enskog_frequency_3d(density, diameter, radial, theta);
}

// Haff's cooling rate zeta = (D+1)/(2D) lambda-bar omega: a pair loses lambda-bar of its relative
// energy |g|^2/4 per unit mass, and the collision-weighted mean of |g|^2 of a Maxwellian is
// 2 (D+1) theta (6 theta in 2-D, 8 theta in 3-D) [docs/model.md §4.3]. 3/4 in 2-D, 2/3 in 3-D.
template <int D>
double cooling_rate(double mean_loss, double omega) {
    return (D + 1.0) / (2.0 * D) * mean_loss * omega;
}

// The paper's procedure [docs/model.md §4.1] on the cell's quasi-particles (c0, c1, c2 in slots
// 0-2; c6, c7 written to slots 3, 4).
template <int D>
CollisionOutcome paper_collisions(QuasiParticles<D>& quasi, const CollisionCell<D>& cell, const Config& config,
                                  const CollisionLaw& law, double cell_volume) {
    static_assert(D == 2 || D == 3, "collisions are written for a 2-D or 3-D gas");
    CollisionOutcome outcome;
    const double theta = cell.covariance->trace() / D;  // [3.11]: (sigma_x^2 + sigma_y^2) / 2 in 2-D
    if (!(theta > 0) || !(cell.count > 0)) return outcome;
    const double n2 = cell.density * cell.density;
    const double d = config.diameter;
    double rate;  // colliding particles per unit volume and time
    if (D == 3)  // [3.8] with n per volume is n omega of 3-D Enskog: `paper` and `kinetic` agree (A2)
        rate = 4.0 * n2 * d * d * cell.radial * std::sqrt(M_PI * theta);  // [3.8]
    else if (config.collision_rate == CollisionRate::Paper)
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

// The kinetic moment form [docs/model.md §4.2]: deviations about c-bar contracted so that theta
// follows Haff's law exactly over the step, theta+ = theta / (1 + zeta dt / 2)^2.
template <int D>
CollisionOutcome kinetic_collisions(QuasiParticles<D>& quasi, const CollisionCell<D>& cell, const Config& config,
                                    const CollisionLaw& law) {
    static_assert(D == 2 || D == 3, "collisions are written for a 2-D or 3-D gas");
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
    const double omega = enskog_frequency<D>(cell.density, config.diameter, cell.radial, theta);
    const double zeta = cooling_rate<D>(law.mean_loss, omega);
    const double factor = 1.0 / (1.0 + 0.5 * zeta * config.dt);
    if (factor == 1.0) return outcome;
    for (int k = 0; k < quasi.size; ++k) quasi.velocity[k] = mean + factor * (quasi.velocity[k] - mean);
    const double theta_after = theta * factor * factor;
    outcome.colliding = cell.count * omega * config.dt;  // each collision involves two particles
    outcome.work = std::min(-0.5 * D * cell.count * config.particle_mass * (theta - theta_after), 0.0);
    return outcome;
}

}  // namespace lpm
