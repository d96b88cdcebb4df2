// Forces on the quasi-particles over one step: drag and gravity with buoyancy [2.1-2.9],
// integrated by `euler` (the paper's [2.8]/[2.9]), `verlet` (trapezoidal, second order) or
// `exponential` (exact for frozen tau_p).
#pragma once

#include "scene/config.hpp"
#include "base/vec.hpp"

#include <algorithm>
#include <cmath>

namespace lpm {

// (1 - e^-x) and (x - 1 + e^-x) for x = dt / tau_p >= 0, without cancellation.
struct RelaxationFactors {
    double decay;     // 1 - e^-x
    double lag;       // x - 1 + e^-x, = x^2/2 - x^3/6 + ...
};

inline RelaxationFactors relaxation_factors(double x) {
    RelaxationFactors f;
    f.decay = -std::expm1(-x);
    if (x < 0.5) {
        // sum_{n>=2} (-x)^n / n!; terms fall by x/n <= 1/4, 25 terms reach round-off
        double term = x * x / 2.0, sum = 0.0;
        for (int n = 3; n < 28 && term != 0.0; ++n) {
            sum += term;
            term *= -x / n;
        }
        f.lag = sum;
    } else {
        f.lag = x - f.decay;
    }
    return f;
}

// The gravity-buoyancy acceleration (1 - rho_f/rho_p) g [2.1] of the config, as a D-vector.
template <int D>
Vec<D> acceleration_of(const Config& config) {
    Vec<D> acceleration;
    for (int a = 0; a < D; ++a) acceleration[a] = config.acceleration[a];
    return acceleration;
}

// Drag relaxation time tau_p for a quasi-particle (or lump) slipping at `slip_speed` through
// fluid, in a cell of volume fraction `phi` [2.3-2.6], [MODEL §2.1].
inline double relaxation_time(const Config& config, double slip_speed, double phi) {
    switch (config.drag) {
        case Drag::Off:
            return INFINITY;
        case Drag::Stokes:
            return config.tau_stokes;
        case Drag::SchillerNaumann: {
            // tau_p = tau_Stokes * 24 / (C_D Re_p) [2.6]; Newton's C_D = 0.44 beyond Re_p = 1000,
            // where Schiller-Naumann itself reaches it (continuous, defined for any speed).
            const double reynolds = config.fluid_density * slip_speed * config.diameter / config.viscosity;  // [2.5]
            if (reynolds < 1000.0)
                return config.tau_stokes / (1.0 + 0.15 * std::pow(reynolds, 0.687));
            return config.tau_stokes * 24.0 / (0.44 * reynolds);
        }
        case Drag::Hindered: {
            // C_D = C_D,single eps^-n, phi clamped at Phi: in 2-D eps = eps_3D = 1 - (2/3) phi, the
            // pseudo-3-D voidage of an area fraction [4.7]; in 3-D phi is a volume fraction, eps = 1 - phi
            const double clamped = std::min(std::max(phi, 0.0), config.max_packing);
            const double voidage = 1.0 - (config.dim == 3 ? 1.0 : 2.0 / 3.0) * clamped;
            return config.tau_stokes * std::pow(voidage, config.hindered_exponent);
        }
    }
    return config.tau_stokes;
}

template <int D>
struct Kick {
    Vec<D> velocity_change;  // Delta v over the step
    Vec<D> displacement;     // s_k
    Vec<D> drag_impulse;     // Delta v minus the gravity part: the drag's share, per particle mass
};

// What a step of length dt with relaxation time tau needs, computed once per distinct tau (a cell
// with the lump basis, or a whole run with Stokes drag) rather than once per quasi-particle.
struct DragStep {
    double tau = INFINITY;
    RelaxationFactors factors{0, 0};  // exponential
    double trapezoid = 1;             // verlet: 1 + dt / (2 tau)
};

inline DragStep drag_step(Integrator integrator, double tau, double dt) {
    DragStep step;
    step.tau = tau;
    if (!std::isfinite(tau)) return step;
    if (integrator == Integrator::Exponential) step.factors = relaxation_factors(dt / tau);
    if (integrator == Integrator::Verlet) step.trapezoid = 1.0 + 0.5 * dt / tau;
    return step;
}

// One quasi-particle of velocity c over a step, the force driven by `drive` (V for the lump
// basis, c itself for the quasi basis), relaxing with drag.tau towards fluid velocity u.
template <int D>
LPM_HOT_INLINE Kick<D> kick(Integrator integrator, const Vec<D>& c, const Vec<D>& drive, const Vec<D>& u,
                            const Vec<D>& acceleration, const DragStep& drag, double dt) {
    Kick<D> out;
    const double tau = drag.tau;
    if (!std::isfinite(tau)) {  // no drag: constant acceleration, exact in both integrators
        out.velocity_change = acceleration * dt;
        out.displacement = c * dt + 0.5 * dt * dt * acceleration;
        out.drag_impulse.setZero();
        return out;
    }
    if (integrator == Integrator::Euler) {
        out.velocity_change = dt * (-(drive - u) / tau + acceleration);  // [2.8]
        out.displacement = (c + 0.5 * out.velocity_change) * dt;          // [2.9]
    } else if (integrator == Integrator::Verlet) {
        // trapezoidal (velocity-Verlet for a velocity-dependent force): Delta v = dt/2 (f(V) +
        // f(V + Delta v)), solved exactly for the linear drag; second order, A-stable
        out.velocity_change = dt * ((u - drive) / tau + acceleration) / drag.trapezoid;
        out.displacement = (c + 0.5 * out.velocity_change) * dt;
    } else {
        const RelaxationFactors& f = drag.factors;
        const Vec<D> terminal_gap = u + tau * acceleration - drive;  // V_inf - V
        out.velocity_change = terminal_gap * f.decay;
        out.displacement = c * dt + terminal_gap * (tau * f.lag);
    }
    out.drag_impulse = out.velocity_change - acceleration * dt;
    return out;
}

template <int D>
Kick<D> kick(Integrator integrator, const Vec<D>& c, const Vec<D>& drive, const Vec<D>& u,
             const Vec<D>& acceleration, double tau, double dt) {
    return kick<D>(integrator, c, drive, u, acceleration, drag_step(integrator, tau, dt), dt);
}

}  // namespace lpm
