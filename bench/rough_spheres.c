#include "rough_spheres.h"

#include "haff_gas.h"

#include <math.h>
#include <stdlib.h>

/* the moment of inertia of a solid sphere, m d^2 / 10, with m = d = 1 */
static const double inertia = 0.1;

static double dot(const double *a, const double *b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

static void cross(const double *a, const double *b, double *out) {
    out[0] = a[1] * b[2] - a[2] * b[1];
    out[1] = a[2] * b[0] - a[0] * b[2];
    out[2] = a[0] * b[1] - a[1] * b[0];
}

/* One impact as a gas draws it: relative velocity g, unit normal n (from particle 1 to 2, g.n > 0)
 * and the standard normal deviates z1, z2 of the two spins (scaled by the rotational temperature
 * when it is used). */
typedef struct impact {
    double g[3], n[3], z1[3], z2[3];
} impact;

static void draw(int dim, uint64_t *seed, impact *s) {
    double dir[3] = {0, 0, 0}, p[3] = {0, 0, 0}, q[3] = {0, 0, 0}, x;
    if (dim == 3) {
        double norm;
        do {
            for (int a = 0; a < 3; ++a) dir[a] = haff_gaussian(seed);
            norm = sqrt(dot(dir, dir));
        } while (norm < 1e-12);
        for (int a = 0; a < 3; ++a) dir[a] /= norm;
        /* |g|-weighted Maxwellian (2 theta per axis): x = |g|^2/4 has density x e^-x, Gamma(2) */
        x = -log(1.0 - haff_uniform(seed)) - log(1.0 - haff_uniform(seed));
        const double axis[3] = {fabs(dir[0]) < 0.6 ? 1.0 : 0.0, fabs(dir[0]) < 0.6 ? 0.0 : 1.0, 0.0};
        cross(dir, axis, p);
        norm = sqrt(dot(p, p));
        for (int a = 0; a < 3; ++a) p[a] /= norm;
        cross(dir, p, q);
        /* the impact point uniform over the disc of radius d normal to g: sin gamma = r */
        const double r = sqrt(haff_uniform(seed)), phi = 2 * M_PI * haff_uniform(seed);
        for (int a = 0; a < 3; ++a) s->n[a] = sqrt(1 - r * r) * dir[a] + r * (cos(phi) * p[a] + sin(phi) * q[a]);
        for (int a = 0; a < 3; ++a) {
            s->z1[a] = haff_gaussian(seed);
            s->z2[a] = haff_gaussian(seed);
        }
    } else {
        const double angle = 2 * M_PI * haff_uniform(seed);
        dir[0] = cos(angle);
        dir[1] = sin(angle);
        p[0] = -dir[1];
        p[1] = dir[0];
        /* in 2-D x = |g|^2/4 has density sqrt(x) e^-x, Gamma(3/2) = Gamma(1/2) + Gamma(1) */
        const double z = haff_gaussian(seed);
        x = z * z / 2 - log(1.0 - haff_uniform(seed));
        /* the impact point uniform over the segment of half-width d: sin gamma = s */
        const double sg = 2 * haff_uniform(seed) - 1;
        for (int a = 0; a < 3; ++a) s->n[a] = sqrt(1 - sg * sg) * dir[a] + sg * p[a];
        s->z1[0] = s->z1[1] = s->z2[0] = s->z2[1] = 0; /* in the plane the spins point along z */
        s->z1[2] = haff_gaussian(seed);
        s->z2[2] = haff_gaussian(seed);
    }
    const double speed = 2 * sqrt(x);
    for (int a = 0; a < 3; ++a) s->g[a] = speed * dir[a];
}

/* Walton's impulse with spin: the contact point's relative velocity g_c = g + (d/2)(w1 + w2) x n
 * decides; sticking (|g_ct| <= tan gamma_0 |g.n|) reverses g_ct to -beta g_ct, J_t = -(m/7)(1 + beta) g_ct;
 * sliding J_t = -(m/2) mu (1 + e) |g.n| g_ct/|g_ct|; J_n = -(m/2)(1 + e) (g.n) n. J acts on particle 1
 * at (d/2) n and -J on particle 2 at -(d/2) n, so both spins change by (d/2) n x J / I. Returns the
 * changes of the pair's translational and rotational energy. */
static void collide(const rough_law *law, const impact *s, double spin, double *translational, double *rotational) {
    const double *g = s->g, *n = s->n;
    double w1[3], w2[3], sum[3], slip[3], gct[3], jump[3];
    for (int a = 0; a < 3; ++a) {
        w1[a] = spin * s->z1[a];
        w2[a] = spin * s->z2[a];
        sum[a] = 0.5 * (w1[a] + w2[a]);
    }
    cross(sum, n, slip);
    const double gn = dot(g, n);
    for (int a = 0; a < 3; ++a) gct[a] = g[a] + slip[a] - gn * n[a]; /* slip is normal to n */
    const double ct = sqrt(dot(gct, gct));
    const double tan_gamma0 = 7 * law->mu * (1 + law->e) / (2 * (1 + law->beta));
    double J[3];
    for (int a = 0; a < 3; ++a) J[a] = -0.5 * (1 + law->e) * gn * n[a];
    if (ct > 0) {
        if (ct <= tan_gamma0 * fabs(gn))
            for (int a = 0; a < 3; ++a) J[a] -= (1 + law->beta) / 7 * gct[a];
        else
            for (int a = 0; a < 3; ++a) J[a] -= 0.5 * law->mu * (1 + law->e) * fabs(gn) * gct[a] / ct;
    }
    double after[3];
    for (int a = 0; a < 3; ++a) after[a] = g[a] + 2 * J[a]; /* g' = g + J/m - (-J/m) */
    *translational = 0.25 * (dot(after, after) - dot(g, g));
    cross(n, J, jump);
    double r = 0;
    for (int a = 0; a < 3; ++a) {
        const double d = 0.5 * jump[a] / inertia;
        r += (w1[a] + d) * (w1[a] + d) - w1[a] * w1[a] + (w2[a] + d) * (w2[a] + d) - w2[a] * w2[a];
    }
    *rotational = 0.5 * inertia * r;
}

/* (m/4) <|g|^2>_c with theta = 1: <|g|^3>/<|g|> = 2 (D + 1) theta */
static double pair_energy(int dim) { return 0.25 * 2 * (dim + 1); }

double rough_spin_share(const rough_law *law) {
    const double gamma0 = atan(7 * law->mu * (1 + law->e) / (2 * (1 + law->beta)));
    const double a = law->mu * (1 + law->e), k = (1 + law->beta) * (1 + law->beta);
    if (law->dim == 3) {
        const double u0 = sin(gamma0) * sin(gamma0);
        return 5.0 / 49 * k * u0 * u0 + 1.25 * a * a * (1 - u0) * (1 - u0);
    }
    const double s0 = sin(gamma0), s3 = s0 * s0 * s0;
    return 10.0 / 147 * k * s3 + 2.5 * a * a * ((1 - s0) - (1 - s3) / 3);
}

void rough_no_spin(const rough_law *law, long samples, uint64_t seed, rough_share *out) {
    double sl = 0, sl2 = 0, sr = 0, sr2 = 0;
    const double norm = pair_energy(law->dim);
    for (long i = 0; i < samples; ++i) {
        impact s;
        draw(law->dim, &seed, &s);
        double t, r;
        collide(law, &s, 0, &t, &r);
        sl += -t / norm;
        sl2 += (t / norm) * (t / norm);
        sr += r / norm;
        sr2 += (r / norm) * (r / norm);
    }
    const double N = (double)samples;
    out->samples = samples;
    out->loss = sl / N;
    out->loss_error = sqrt(fmax(sl2 / N - out->loss * out->loss, 0) / (N - 1));
    out->rotation = sr / N;
    out->rotation_error = sqrt(fmax(sr2 / N - out->rotation * out->rotation, 0) / (N - 1));
    /* quadrature: |g| = 1 along x, the angle's sine (2-D) or squared sine (3-D) on a midpoint grid */
    enum { K = 200000 };
    double ql = 0, qr = 0;
    for (int k = 0; k < K; ++k) {
        const double v = (k + 0.5) / K, sg = law->dim == 3 ? sqrt(v) : v;
        impact s = {{1, 0, 0}, {sqrt(1 - sg * sg), sg, 0}, {0, 0, 0}, {0, 0, 0}};
        double t, r;
        collide(law, &s, 0, &t, &r);
        ql += -t / 0.25;
        qr += r / 0.25;
    }
    out->loss_quadrature = ql / K;
    out->rotation_quadrature = qr / K;
}

static void losses(const rough_law *law, const impact *set, long samples, double R, double *lt, double *lr) {
    const double spin = sqrt(R / inertia); /* I <w_a^2> / m = theta_r = R theta, theta = 1 */
    double st = 0, sr = 0;
    for (long i = 0; i < samples; ++i) {
        double t, r;
        collide(law, &set[i], spin, &t, &r);
        st += t;
        sr += r;
    }
    const double norm = pair_energy(law->dim) * (double)samples;
    *lt = -st / norm;
    *lr = sr / norm;
}

/* Lambda_t, Lambda_r on the grid R_k = top (k/G)^2, k = 0..G (dense near R = 0, where they change
 * fastest), linear in between; R is clamped to the grid */
enum { G = 64 };
typedef struct loss_grid {
    double top, t[G + 1], r[G + 1];
} loss_grid;

static void fill_grid(const rough_law *law, const impact *set, long samples, double top, loss_grid *grid) {
    grid->top = top;
    for (int k = 0; k <= G; ++k) losses(law, set, samples, top * k * k / ((double)G * G), &grid->t[k], &grid->r[k]);
}

static void look_up(const loss_grid *grid, double R, double *lt, double *lr) {
    const double pos = sqrt(fmin(fmax(R, 0), grid->top) / grid->top) * G;
    const int at = pos >= G ? G - 1 : (int)pos;
    /* linear in R between the nodes */
    const double r0 = grid->top * at * at / ((double)G * G), r1 = grid->top * (at + 1) * (at + 1) / ((double)G * G);
    const double x = (fmin(fmax(R, 0), grid->top) - r0) / (r1 - r0);
    *lt = (1 - x) * grid->t[at] + x * grid->t[at + 1];
    *lr = (1 - x) * grid->r[at] + x * grid->r[at + 1];
}

int rough_two_temperature(const rough_law *law, double lambda_bar, double rotation, long samples, uint64_t seed,
                          double duration, rough_gas *out) {
    impact *set = malloc((size_t)samples * sizeof *set);
    loss_grid *grid = malloc(sizeof *grid);
    if (!set || !grid) {
        free(set);
        free(grid);
        return -1;
    }
    for (long i = 0; i < samples; ++i) draw(law->dim, &seed, &set[i]);
    const double dofs = law->dim == 3 ? 1.0 : 2.0; /* D / D_r */
    double lt0, lr0, lt, lr;
    losses(law, set, samples, 0, &lt0, &lr0);
    /* the first root of f(R) = (D/D_r) Lambda_r + R Lambda_t (positive at 0) on a geometric scan */
    out->fixed_point = 0;
    out->t0_fixed = 0;
    out->f_min = INFINITY;
    out->f_min_at = 0;
    double previous = 0;
    for (double R = 1e-3; R <= 1e3; R *= 1.2) {
        losses(law, set, samples, R, &lt, &lr);
        const double f = dofs * lr + R * lt;
        if (f < out->f_min) {
            out->f_min = f;
            out->f_min_at = R;
        }
        if (f < 0) {
            double lo = previous, hi = R;
            for (int it = 0; it < 60 && hi - lo > 1e-12 * hi; ++it) {
                const double mid = 0.5 * (lo + hi);
                losses(law, set, samples, mid, &lt, &lr);
                if (dofs * lr + mid * lt > 0) lo = mid;
                else hi = mid;
            }
            out->fixed_point = 0.5 * (lo + hi);
            losses(law, set, samples, out->fixed_point, &lt, &lr);
            out->t0_fixed = lt0 / lt;
            break;
        }
        previous = R;
    }
    const double cos2 = law->dim == 3 ? 0.5 : 2.0 / 3.0; /* <cos^2 gamma> over the impact geometry */
    out->loss_limit = cos2 * ((1 - law->e * law->e) - law->mu * law->mu * (1 + law->e) * (1 + law->e));
    out->t0_limit = out->loss_limit > 0 ? lambda_bar / out->loss_limit : INFINITY;
    out->t0_dissipated = lambda_bar / (lambda_bar - rotation);
    out->duration = duration;
    /* the run from R = 0; the grid grows until it covers the R the run reaches */
    double top = out->fixed_point > 0 ? out->fixed_point : 2;
    for (;;) {
        fill_grid(law, set, samples, top, grid);
        double theta = 1, theta_r = 0, sxx = 0, sxy = 0;
        const int per_sample = 10, count = (int)lround(duration / 0.01);
        const double h = 0.01 / per_sample;
        for (int j = 1; j <= count; ++j) {
            for (int sub = 0; sub < per_sample; ++sub) { /* RK4 */
                double k[4][2];
                const double y[2] = {theta, theta_r};
                for (int stage = 0; stage < 4; ++stage) {
                    const double f = stage == 0 ? 0 : stage == 3 ? 1 : 0.5;
                    double z[2];
                    for (int c = 0; c < 2; ++c) z[c] = stage == 0 ? y[c] : y[c] + f * h * k[stage - 1][c];
                    double Lt, Lr;
                    look_up(grid, z[1] / z[0], &Lt, &Lr);
                    const double rate = 2 / lt0 * pow(z[0], 1.5);
                    k[stage][0] = -rate * Lt;
                    k[stage][1] = rate * dofs * Lr;
                }
                theta += h / 6 * (k[0][0] + 2 * k[1][0] + 2 * k[2][0] + k[3][0]);
                theta_r += h / 6 * (k[0][1] + 2 * k[1][1] + 2 * k[2][1] + k[3][1]);
            }
            const double tau = 0.01 * j;
            sxx += tau * tau;
            sxy += tau * (sqrt(1 / theta) - 1);
        }
        out->t0_fit = sxx / sxy;
        out->ratio_end = theta_r / theta;
        if (out->fixed_point > 0 || out->ratio_end <= top) break;
        top *= 4;
    }
    losses(law, set, samples, out->ratio_end, &lt, &lr);
    out->t0_local_end = lt0 / lt;
    free(set);
    free(grid);
    return 0;
}

double rough_conservation_check(int dim, double e, double beta, double mu, long samples, uint64_t seed) {
    const rough_law law = {dim, e, beta, mu};
    double worst = 0;
    for (long i = 0; i < samples; ++i) {
        impact s;
        draw(dim, &seed, &s);
        double t, r;
        collide(&law, &s, sqrt(1 / inertia), &t, &r);
        worst = fmax(worst, fabs(t + r) / (0.25 * dot(s.g, s.g)));
    }
    return worst;
}
