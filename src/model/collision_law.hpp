// The law of one binary impact [3.5-3.7], [3.14-3.18], [docs/model.md §4]: radial distribution
// functions at contact, Walton's impulse and its loss averaged over the impact geometry of a 2-D
// or 3-D gas. Spheres, angular velocity neglected.
#pragma once

#include "base/cube_root.hpp"
#include "base/vec.hpp"
#include "scene/config.hpp"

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
            const double g = 1.0 / (1.0 - cube_root(p / max_packing));  // [3.5] (std::cbrt's bits)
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
        case Radial::CS: {  // Carnahan-Starling, hard spheres: (1 - phi/2) / (1 - phi)^3
            const double p = std::min(phi, 1.0 - 1e-6);
            const double hole = 1.0 - p;
            return (1.0 - 0.5 * p) / (hole * hole * hole);
        }
    }
    return 1.0;
}

// tan gamma_0 = 7 mu_c (1 + e) / (2 (1 + beta)) [3.14]: sticking below, sliding above.
inline double critical_tangent(double e, double beta, double mu) {
    return 7.0 * mu * (1.0 + e) / (2.0 * (1.0 + beta));
}

// Walton's loss lambda(gamma) = 1 - |g'|^2/|g|^2 depends on the impact angle only; with
// s = sin gamma, c = cos gamma, a = mu_c (1 + e), b = (5 - 2 beta)/7 it is
// 1 - e^2 c^2 - b^2 s^2 sticking and 1 - e^2 c^2 - (s - a c)^2 sliding [docs/model.md §4].
// lambda-bar is its mean over a uniform impact parameter: in 2-D s uniform on [-1, 1].
inline double mean_walton_loss_2d(double e, double beta, double mu) {
    const double t = critical_tangent(e, beta, mu);
    const double s0 = t / std::sqrt(1.0 + t * t);
    const double a = mu * (1.0 + e), b = (5.0 - 2.0 * beta) / 7.0;
    const double s3 = s0 * s0 * s0;
    return 1.0 - 2.0 * e * e / 3.0 - b * b * s3 / 3.0 - (1.0 - s3) / 3.0 +
           (2.0 * a / 3.0) * std::pow(1.0 - s0 * s0, 1.5) - a * a * ((1.0 - s0) - (1.0 - s3) / 3.0);
}

// In 3-D the impact parameter is uniform over the disc of radius d, so u = s^2 is uniform on
// [0, 1]; sticking for u < u0 = T^2/(1 + T^2). The cross term of sliding integrates to
// I = int_u0^1 sqrt(u (1 - u)) du = (pi/2 - gamma_0)/4 + sin(4 gamma_0)/16 [docs/model.md §4.3].
inline double mean_walton_loss_3d(double e, double beta, double mu) {
    const double t = critical_tangent(e, beta, mu);
    const double spread = 1.0 + t * t;
    const double u0 = t * t / spread, rest = 1.0 / spread;  // rest = 1 - u0 without cancellation
    const double a = mu * (1.0 + e), b = (5.0 - 2.0 * beta) / 7.0;
    const double sin_4gamma0 = 4.0 * t * (1.0 - t * t) / (spread * spread);
    const double cross = 0.25 * std::atan2(1.0, t) + sin_4gamma0 / 16.0;  // pi/2 - gamma_0 = atan2(1, T)
    return 1.0 - 0.5 * e * e - 0.5 * b * b * u0 * u0 - 0.5 * (1.0 - u0 * u0) + 2.0 * a * cross -
           0.5 * a * a * rest * rest;
}

// lambda-bar for a gas of dimension dim, 2 or 3 (the procedures refuse any other), clamped to
// [0, 1] against round-off.
inline double mean_walton_loss(int dim, double e, double beta, double mu) {
    const double loss = dim == 3 ? mean_walton_loss_3d(e, beta, mu) : mean_walton_loss_2d(e, beta, mu);
    return std::min(std::max(loss, 0.0), 1.0);
}

// The restitution law of one binary impact, with what follows from it once for a gas of the
// lattice's dimension (2 or 3).
struct CollisionLaw {
    double restitution = 0.8;             // e
    double tangential_restitution = 0.1;  // beta
    double friction = 0.1;                // mu_c
    double critical_tangent = 0;          // tan gamma_0 [3.14]
    double mean_loss = 0;                 // lambda-bar: Walton's loss averaged over the impact geometry

    CollisionLaw() = default;
    CollisionLaw(double e, double beta, double mu, int dim)
        : restitution(e), tangential_restitution(beta), friction(mu),
          critical_tangent(lpm::critical_tangent(e, beta, mu)),
          mean_loss(mean_walton_loss(dim, e, beta, mu)) {}
};

// Walton's impulse on particle 1 for relative velocity g = v1 - v2 and unit normal n (A4, A7):
// sliding J = -(m/2)(1+e) g_n - (m/2) mu (1+e) |g.n| t, sticking J = -(m/2)(1+e) g_n - (m/7)(1+beta) g_t.
// Even in n, applied whatever the sign of g.n; g = 0 gives J = 0. The same in 2-D and 3-D: the
// impact happens in the plane of g and n.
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

}  // namespace lpm
