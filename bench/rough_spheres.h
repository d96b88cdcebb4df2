/* Rough spheres with spin under Walton's impulse (normal restitution e, tangential restitution beta,
 * Coulomb friction mu_c; solid spheres, moment of inertia m d^2/10): what the lumped model, which
 * has no spin, leaves out. Written here from the mechanics of one impact, not taken from the
 * library; used by the study (bench/haff_cooling.c) for docs/haff.md and docs/haff-3d.md.
 *
 * A gas of dimension dim (2: spheres moving in a plane, spinning about its normal; 3: spheres in
 * space, spinning about any axis). Units: m = d = 1, translational temperature theta = 1 (the
 * variance of a particle's velocity per axis). Collisions are drawn as a gas makes them: the
 * relative velocity g from a Maxwellian weighted by |g| (the rate), the impact point uniform over
 * the cross-section (a segment in 2-D, a disc in 3-D), and, where the gas has a rotational
 * temperature theta_r = R theta (I <omega_a^2> / m per rotational degree of freedom), the two
 * spins from independent Maxwellians. Energies are in units of a pair's mean relative kinetic
 * energy at impact, (m/4) <|g|^2>_c = (m/4) 2 (D + 1) theta. */
#ifndef LPM_ROUGH_SPHERES_H
#define LPM_ROUGH_SPHERES_H

#include <stdint.h>

typedef struct rough_law {
    int dim;        /* 2 or 3 */
    double e;       /* normal restitution */
    double beta;    /* tangential restitution */
    double mu;      /* Coulomb friction */
} rough_law;

/* Collisions of particles without spin before the impact. */
typedef struct rough_share {
    double loss, loss_error;         /* Monte Carlo: translational energy lost, lambda-bar (with its
                                      * standard error) */
    double rotation, rotation_error; /* Monte Carlo: the part of it that goes into the spins */
    double loss_quadrature;          /* the same two by a quadrature over the impact geometry (the loss */
    double rotation_quadrature;      /* of one impact depends on its angle only) */
    long samples;
} rough_share;

/* A gas that carries spin: the two-temperature estimate (molecular chaos, Maxwellian translational
 * and rotational velocities, no correlation between them). With Lambda_t(R) the translational loss
 * and Lambda_r(R) the rotational gain per collision at theta_r = R theta (Lambda_t(0) = lambda-bar,
 * Lambda_r(0) = the rotation of rough_share), in units of the lumped model's t0 (tau = t/t0):
 *   d theta / d tau = -(2/lambda-bar) Lambda_t(R) theta^(3/2),
 *   d theta_r / d tau = (2/lambda-bar) (D/D_r) Lambda_r(R) theta^(3/2)   (D_r = 1 in 2-D, 3 in 3-D),
 * so R moves as f(R) = (D/D_r) Lambda_r(R) + R Lambda_t(R). Started without spin (R = 0, f > 0), R
 * grows to the first root R* of f, where both temperatures then follow Haff's law with one rate, or,
 * where f has no root, without bound: with large spins every impact slides, the friction takes
 * energy out of the spins at a rate that falls behind the translational cooling, and Lambda_t tends
 * to <cos^2 gamma> ((1 - e^2) - mu^2 (1 + e)^2). Lambda_t(0) of the same samples stands for lambda-bar in
 * the ratios, so that the estimate with R held at 0 is the lumped model exactly. */
typedef struct rough_gas {
    double fixed_point;     /* R*, the first root of f on R in [1e-3, 1e3]; 0 where there is none */
    double t0_fixed;        /* Lambda_t(0) / Lambda_t(R*): the long-time t0 over the lumped model's; 0 without R* */
    double f_min, f_min_at; /* the smallest f on that scan and where */
    double loss_limit;      /* Lambda_t as R -> infinity */
    double t0_limit;        /* lambda-bar / loss_limit: the t0 ratio there */
    double t0_dissipated;   /* lambda-bar / (lambda-bar - rotation): the t0 were only the truly dissipated
                             * share of the no-spin collisions lost, over the lumped model's */
    double t0_fit;          /* the t0 fitted to theta(tau) over [0, duration], started at R = 0, with the
                             * study's fit (samples every 0.01 t0), over the lumped model's */
    double ratio_end;       /* R at the end of the run */
    double t0_local_end;    /* Lambda_t(0) / Lambda_t(R_end): the local t0 ratio at the end */
    double duration;        /* in t0 */
} rough_gas;

/* The closed form of the spins' share of a no-spin impact, averaged like lambda-bar: a sticking
 * impact gives the spins 10 (1 + beta)^2 sin^2 gamma / 49 of the pair's relative kinetic energy,
 * a sliding one (5/2) a^2 cos^2 gamma (a = mu (1 + e)); over sin^2 gamma uniform (3-D) this is
 * (5/49)(1 + beta)^2 u0^2 + (5/4) a^2 (1 - u0)^2 with u0 = sin^2 gamma_0, over sin gamma uniform (2-D)
 * (10/147)(1 + beta)^2 s0^3 + (5/2) a^2 ((1 - s0) - (1 - s0^3)/3) with s0 = sin gamma_0. */
double rough_spin_share(const rough_law *law);

void rough_no_spin(const rough_law *law, long samples, uint64_t seed, rough_share *out);

/* Solves the estimate; Lambda_t, Lambda_r by Monte Carlo with the same samples at every R.
 * Returns 0 on success, -1 if memory ran out. */
int rough_two_temperature(const rough_law *law, double lambda_bar, double rotation, long samples, uint64_t seed,
                          double duration, rough_gas *out);

/* The largest |Delta E_t + Delta E_r| / (|g|^2/4) over samples impacts of spinning particles at
 * R = 1: 0 up to round-off for perfectly elastic, perfectly rough spheres (e = beta = 1) or smooth
 * ones (mu = 0), a check of the spin mechanics. */
double rough_conservation_check(int dim, double e, double beta, double mu, long samples, uint64_t seed);

#endif
