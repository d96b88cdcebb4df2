// Unit tests of the collision stage [MODEL §4]: Walton's impulse, the averaged loss, the radial
// functions, the paper's split and the kinetic moment form (2-D; 3-D in unit_collisions_3d.cpp).
#include "model/collisions.hpp"
#include "unit_collisions_support.hpp"

#include <cmath>
#include <random>

#include <csetjmp>
#include <cstdarg>
#include <cstddef>
#include <cstdint>
extern "C" {
#include <cmocka.h>  // Debian's cmocka 1.1 header has no extern "C" of its own
}

using namespace lpm;
using V2 = Vec<2>;

static double energy(const V2& a, const V2& b) { return a.squaredNorm() + b.squaredNorm(); }

// >= 100 000 random impacts, with head-on, grazing, zero relative velocity and zero-length normals.
static void test_impacts_conserve_momentum_and_never_gain_energy(void**) {
    std::mt19937_64 random(10);
    std::uniform_real_distribution<double> unit(0, 1);
    std::normal_distribution<double> normal(0, 1);
    long impacts = 0, sticking = 0, sliding = 0;
    for (int i = 0; i < 120000; ++i) {
        const CollisionLaw law(unit(random), unit(random), i % 5 == 0 ? 0.0 : 2.0 * unit(random), 2);
        V2 c1(normal(random), normal(random)), c2(normal(random), normal(random));
        V2 n(normal(random), normal(random));
        switch (i % 6) {
            case 1: n = c1 - c2; break;                                        // head-on
            case 2: n = V2(-(c1 - c2)[1], (c1 - c2)[0]); break;                // grazing
            case 3: c2 = c1; break;                                            // no relative velocity
            case 4: n = V2::Zero(); break;                                     // zero-length normal
            default: break;
        }
        const Pair<2> after = collide_with_normal<2>(c1, c2, n, law);
        const Pair<2> averaged = collide_averaged<2>(c1, c2, law);
        const double before = energy(c1, c2);
        for (const Pair<2>& p : {after, averaged}) {
            assert_true(((p.first + p.second) - (c1 + c2)).norm() <= 1e-15 * (c1.norm() + c2.norm() + 1));
            assert_true(energy(p.first, p.second) <= before * (1 + 4e-16) + 1e-300);
        }
        if (n.norm() > 0 && (c1 - c2).norm() > 0) {
            const V2 g = c1 - c2, unit_n = n / n.norm();
            const double gt = (g - g.dot(unit_n) * unit_n).norm();
            (gt > law.critical_tangent * std::fabs(g.dot(unit_n)) ? sliding : sticking) += 1;
        }
        ++impacts;
    }
    print_message("%ld impacts (%ld sliding, %ld sticking): momentum kept, energy never gained\n", impacts,
                  sliding, sticking);
    assert_true(sliding > 10000 && sticking > 10000);
}

static void test_elastic_frictionless_keeps_energy(void**) {
    std::mt19937_64 random(11);
    std::normal_distribution<double> normal(0, 1);
    const CollisionLaw law(1.0, 0.3, 0.0, 2);
    for (int i = 0; i < 100000; ++i) {
        const V2 c1(normal(random), normal(random)), c2(normal(random), normal(random)), n(normal(random), normal(random));
        const Pair<2> after = collide_with_normal<2>(c1, c2, n, law);
        assert_true(std::fabs(energy(after.first, after.second) - energy(c1, c2)) <= 1e-14 * energy(c1, c2));
        // the normal relative velocity is reversed: g'.n = -g.n
        const V2 u = n / n.norm();
        assert_true(std::fabs((after.first - after.second).dot(u) + (c1 - c2).dot(u)) <= 1e-13 * (c1 - c2).norm());
    }
    assert_true(std::fabs(law.mean_loss) < 1e-15);
}

// lambda-bar = <1 - |g'|^2/|g|^2> over sin(gamma) uniform on [-1, 1] (2-D), by quadrature.
static double quadrature_mean_loss(const CollisionLaw& law) {
    const int points = 200000;
    double sum = 0;
    const V2 g(1.0, 0.0);
    for (int i = 0; i < points; ++i) {
        const double s = -1.0 + (i + 0.5) * 2.0 / points;  // sin(gamma), midpoint rule
        const V2 n(std::sqrt(1 - s * s), s);                // impact normal at angle gamma to g
        const V2 dv = walton_impulse<2>(g, n, 1.0, law);
        sum += 1.0 - (g + 2.0 * dv).squaredNorm();
    }
    return sum / points;
}

static void test_mean_loss_matches_walton_average(void**) {
    const CollisionLaw paper(0.8, 0.1, 0.1, 2);
    print_message("lambda-bar(e=0.8, beta=0.1, mu=0.1) = %.6f, quadrature %.6f\n", paper.mean_loss,
                  quadrature_mean_loss(paper));
    assert_true(std::fabs(paper.mean_loss - 0.3333) < 5e-5);
    std::mt19937_64 random(12);
    std::uniform_real_distribution<double> unit(0, 1);
    for (int i = 0; i < 40; ++i) {
        const CollisionLaw law(unit(random), unit(random), 1.5 * unit(random), 2);
        assert_true(std::fabs(law.mean_loss - quadrature_mean_loss(law)) < 1e-6);
    }
    // frictionless: (2/3)(1 - e^2)
    assert_true(std::fabs(CollisionLaw(0.9, 0.5, 0.0, 2).mean_loss - (2.0 / 3.0) * (1 - 0.81)) < 1e-15);
}

static void test_averaged_loses_exactly_mean_loss(void**) {
    const CollisionLaw law(0.8, 0.1, 0.1, 2);
    const V2 c1(0.3, -1.2), c2(-0.7, 0.4);
    const Pair<2> after = collide_averaged<2>(c1, c2, law);
    const double before = (c1 - c2).squaredNorm(), now = (after.first - after.second).squaredNorm();
    assert_true(std::fabs(1.0 - now / before - law.mean_loss) < 1e-15);
}

static void test_radial_functions_finite(void**) {
    for (Radial radial : {Radial::A, Radial::B, Radial::C, Radial::H, Radial::CS}) {
        double previous = 0;
        for (double phi : {0.0, 0.1, 0.3, 0.5, 0.63, 0.64, 0.7, 0.99, 1.0, 5.0, 1e6}) {
            const double g = radial_distribution(radial, phi, 0.64);
            assert_true(std::isfinite(g) && g > 0);
            assert_true(g >= previous);  // non-decreasing, flat beyond the clamp
            previous = g;
        }
    }
    // the paper's [3.7] is 1 + 4 phi g0 (6.9 at phi = 0.4); Henderson's hard-disk value 1.85
    assert_true(std::fabs(radial_distribution(Radial::C, 0.4, 0.64) - 6.85) < 0.01);
    assert_true(std::fabs(radial_distribution(Radial::H, 0.4, 0.64) - (1 - 0.175) / 0.36) < 1e-15);
    assert_true(std::fabs(radial_distribution(Radial::B, 0.3, 0.64) / radial_distribution(Radial::A, 0.3, 0.64) - 0.6) < 1e-15);
}

// Carnahan-Starling (1 - phi/2)/(1 - phi)^3 for spheres, clamped at 1 - 1e-6 like g0_h.
static void test_carnahan_starling(void**) {
    const double cases[][2] = {{0.0, 1.0}, {0.1, 0.95 / 0.729}, {0.3, 0.85 / 0.343}, {0.4, 0.8 / 0.216}, {0.5, 6.0}};
    for (const auto& c : cases) {
        assert_true(std::fabs(radial_distribution(Radial::CS, c[0], 0.64) - c[1]) < 1e-14 * c[1]);
        // it does not depend on the maximum packing
        assert_true(radial_distribution(Radial::CS, c[0], 0.3) == radial_distribution(Radial::CS, c[0], 0.64));
    }
    const double clamp = radial_distribution(Radial::CS, 1.0 - 1e-6, 0.64);
    assert_true(std::isfinite(clamp) && clamp > 4e17 && clamp < 6e17);  // finite, as g0_h is
    for (double phi : {1.0, 2.0, 1e6}) assert_true(radial_distribution(Radial::CS, phi, 0.64) == clamp);
    assert_true(radial_distribution(Radial::CS, -0.5, 0.64) == 1.0);
}

static QuasiParticles<2> paper_lump(const V2& v, const V2& sigma) {
    LumpMoments<2> lump;
    lump.count = 10;
    lump.mean = v;
    lump.covariance = Mat<2>::Zero();
    lump.covariance(0, 0) = sigma[0] * sigma[0];
    lump.covariance(1, 1) = sigma[1] * sigma[1];
    lump.rms_speed = std::sqrt(v.squaredNorm() + lump.covariance.trace());
    return paper_dispersion(lump);
}

static void test_paper_split_caps_and_conserves_counts(void**) {
    const CollisionLaw law(0.8, 0.1, 0.1, 2);
    for (double density : {1.0, 1e3, 1e9}) {  // from few collisions to N_c >> N (capped)
        for (ImpactNormal normal : {ImpactNormal::Paper, ImpactNormal::Averaged}) {
            QuasiParticles<2> quasi = paper_lump(V2(0.1, 0.02), V2(0.03, 0.05));
            const double energy_before = [&] {
                double e = 0;
                for (int k = 0; k < quasi.size; ++k) e += quasi.fraction[k] * quasi.velocity[k].squaredNorm();
                return e;
            }();
            const Mat<2> covariance = (Mat<2>() << 0.03 * 0.03, 0, 0, 0.05 * 0.05).finished();
            const CollisionCell<2> cell{10.0, density, 2.0, V2(0.3, -0.9), &covariance};
            const Config config = collision_config(CollisionRate::Paper, normal);
            const CollisionOutcome out = paper_collisions<2>(quasi, cell, config, law, 10.0 / density);
            assert_true(out.colliding > 0 && out.colliding <= 10.0);
            assert_true(out.work <= 0);
            double total = 0, e = 0;
            for (int k = 0; k < 5; ++k) {
                assert_true(quasi.fraction[k] >= 0);
                total += quasi.fraction[k];
                e += quasi.fraction[k] * quasi.velocity[k].squaredNorm();
            }
            assert_true(std::fabs(total - 1) < 1e-15);
            // the stage's energy change is exactly the reported collision work
            assert_true(std::fabs(0.5 * config.particle_mass * 10.0 * (e - energy_before) - out.work) <=
                        1e-12 * config.particle_mass * energy_before);
            if (density == 1e9) assert_true(out.colliding == 10.0 && quasi.fraction[0] == 0);
        }
    }
}

static void test_kinetic_form_exact_haff_factor(void**) {
    const CollisionLaw law(0.9, 0.1, 0.0, 2);
    std::mt19937_64 random(13);
    std::normal_distribution<double> normal(0, 1);
    for (double dt : {1e-3, 1.0, 1e3}) {
        QuasiParticles<2> quasi;
        quasi.size = 5;
        for (int k = 0; k < 5; ++k) {
            quasi.fraction[k] = 0.2;
            quasi.velocity[k] = V2(normal(random), normal(random));
        }
        V2 mean = V2::Zero();
        for (int k = 0; k < 5; ++k) mean += 0.2 * quasi.velocity[k];
        double theta = 0;
        for (int k = 0; k < 5; ++k) theta += 0.2 * (quasi.velocity[k] - mean).squaredNorm() / 2;
        Config config = collision_config(CollisionRate::Kinetic, ImpactNormal::Averaged);
        config.dt = dt;
        const Mat<2> unused = Mat<2>::Zero();
        const CollisionCell<2> cell{50.0, 200.0, 1.5, V2::Zero(), &unused};
        const CollisionOutcome out = kinetic_collisions<2>(quasi, cell, config, law);
        V2 mean_after = V2::Zero();
        for (int k = 0; k < 5; ++k) mean_after += 0.2 * quasi.velocity[k];
        double theta_after = 0;
        for (int k = 0; k < 5; ++k) theta_after += 0.2 * (quasi.velocity[k] - mean_after).squaredNorm() / 2;
        const double zeta = 0.75 * law.mean_loss * enskog_frequency_2d(200.0, 0.004, 1.5, theta);
        assert_true((mean_after - mean).norm() < 1e-15);
        assert_true(std::fabs(theta_after - theta / std::pow(1 + 0.5 * zeta * dt, 2)) < 1e-14 * theta);
        assert_true(out.work <= 0 && theta_after <= theta);
    }
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_impacts_conserve_momentum_and_never_gain_energy),
        cmocka_unit_test(test_elastic_frictionless_keeps_energy),
        cmocka_unit_test(test_mean_loss_matches_walton_average),
        cmocka_unit_test(test_averaged_loses_exactly_mean_loss),
        cmocka_unit_test(test_radial_functions_finite),
        cmocka_unit_test(test_carnahan_starling),
        cmocka_unit_test(test_paper_split_caps_and_conserves_counts),
        cmocka_unit_test(test_kinetic_form_exact_haff_factor),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
