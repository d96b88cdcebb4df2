// The flux of a hindered suspension through a cell face (packing = on, drag = hindered;
// docs/model.md §8). In Kynch's theory a suspension whose particles all drift at the terminal
// velocity w(phi) of their local phi carries the flux f(phi) = phi w(phi) along each axis, and
// phi obeys d phi/dt + div f = 0: its disturbances travel at the kinematic-wave speed f'(phi),
// which runs against the particles once phi is past the maximum of f (phi ~ 0.27 for n = 4.65).
// A donor cell that moves every particle of a cell at its own cell's speed then takes the flux
// from the wrong side (upwind for the particles, downwind for the waves), and a settling
// suspension clusters into alternating rows. Godunov's flux, the exact solution of the Riemann
// problem between two cells' uniform suspensions at their face, takes it from the right side
// whatever the sign of f':
//   F(phi_a -> phi_b) = min of g over [phi_a, phi_b] if phi_a <= phi_b, else max over [phi_b, phi_a],
// with g = f along the direction from a to b.
#pragma once

#include "base/vec.hpp"
#include "model/packing.hpp"
#include "scene/config.hpp"

#include <algorithm>
#include <cmath>

namespace lpm {

// Kynch's flux along `axis` (m/s, a volume fraction times a speed) of a suspension at phi in the
// fluid velocity `fluid`: phi times the terminal velocity u + tau_p(|u|, phi) a of its particles
// (the resting drift of model/packing.hpp).
template <int D>
double drift_flux(const Config& config, const Vec<D>& fluid, const Vec<D>& acceleration, double phi, int axis) {
    return phi * resting_drift<D>(config, fluid, phi, acceleration)[axis];
}

// Godunov's flux from a state at `from` to one at `to` for a flux g(phi) (positive: from -> to).
// g is any smooth function; its extremum over the interval is found by sampling it at
// kSamples points and refining the best interior sample by 24 golden sections (the bracket
// shrinks to 1e-5 of its width; g is flat at its extremum, so its value is found to ~1e-10 of
// its scale): deterministic, and exact to far below the scheme's own error.
template <class Flux>
double godunov_flux(Flux&& g, double from, double to) {
    const bool lowest = from <= to;  // the min over [from, to], else the max over [to, from]
    const double lo = std::min(from, to), hi = std::max(from, to);
    const auto better = [lowest](double a, double b) { return lowest ? a < b : a > b; };
    constexpr int kSamples = 9;
    double best = g(lo);
    int best_at = 0;
    const double step = (hi - lo) / (kSamples - 1);
    for (int k = 1; k < kSamples; ++k) {
        const double value = g(k == kSamples - 1 ? hi : lo + k * step);
        if (better(value, best)) {
            best = value;
            best_at = k;
        }
    }
    if (best_at == 0 || best_at == kSamples - 1 || !(hi > lo)) return best;
    // golden sections on the bracket around the best sample
    constexpr double kGolden = 0.6180339887498949;
    double a = lo + (best_at - 1) * step, b = lo + (best_at + 1) * step;
    double x1 = b - kGolden * (b - a), x2 = a + kGolden * (b - a);
    double g1 = g(x1), g2 = g(x2);
    for (int it = 0; it < 24; ++it) {
        if (better(g1, g2)) {
            b = x2;
            x2 = x1;
            g2 = g1;
            x1 = b - kGolden * (b - a);
            g1 = g(x1);
        } else {
            a = x1;
            x1 = x2;
            g1 = g2;
            x2 = a + kGolden * (b - a);
            g2 = g(x2);
        }
    }
    return better(g1, best) ? g1 : better(g2, best) ? g2 : best;
}

// How much a free lump's displacement towards a face is scaled so that what crosses it is the
// Godunov flux instead of the donor cell's: F / g(phi_a), where g(phi_a) > 0 is the lump's own
// flux towards the face. 0 where F <= 0 (the face's solution sends nothing this way); at most
// 1 / courant, so that the crossing fraction stays at most the cell; 1 where the lump drifts away
// from the face or crosses more than a cell a step (a jump past the neighbour, where the face's
// Riemann problem says nothing).
template <class Flux>
double face_flux_scale(Flux&& g, double phi_from, double phi_to, double courant) {
    const double own = g(phi_from);
    if (!(own > 0) || !(courant < 1.0)) return 1.0;
    if (phi_to == phi_from) return 1.0;
    const double face = godunov_flux(g, phi_from, phi_to);
    if (!(face > 0)) return 0.0;
    return std::min(face / own, 1.0 / courant);
}

// The share of a lump at phi_from that leaves through a face it does not drift towards
// (g(phi_from) <= 0 < F: a fan, the dilute edge of a dense layer leaving it, as under a fluidised
// plug): Godunov's flux times `to_cells` = dt / (phi_from h), at most the whole lump.
template <class Flux>
double fan_share(Flux&& g, double phi_from, double phi_to, double to_cells) {
    const double face = godunov_flux(g, phi_from, phi_to);
    if (!(face > 0)) return 0.0;
    return std::min(face * to_cells, 1.0);
}

}  // namespace lpm
