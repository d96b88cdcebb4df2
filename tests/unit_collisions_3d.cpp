// Unit tests of the collision stage in 3-D [docs/model.md §4]: Walton's impulse on 3-D impacts,
// the mean loss lambda-bar over the 3-D impact geometry (Monte Carlo), the averaged normal, the
// kinetic moment form on the 7 quasi-particles of the conservative dispersion, the paper's split
// and the impact normal from 3-D offsets.
#include "model/collisions.hpp"
#include "unit_collisions_support.hpp"

#include <Eigen/Geometry>  // cross()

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
using V3 = Vec<3>;

static V3 gaussian(std::mt19937_64& random) {
    std::normal_distribution<double> normal(0, 1);
    const double x = normal(random), y = normal(random), z = normal(random);
    return V3(x, y, z);
}

// Walton's loss fraction at impact angle gamma (s = sin, c = cos), written out from its two
// regimes, independently of walton_impulse.
static double walton_loss(const CollisionLaw& law, double s, double c) {
    const double e = law.restitution, a = law.friction * (1 + e), b = (5 - 2 * law.tangential_restitution) / 7;
    const bool sticking = s <= law.critical_tangent * c;
    const double tangential = sticking ? b * s : s - a * c;
    return 1 - e * e * c * c - tangential * tangential;
}

// >= 100 000 random 3-D impacts, head-on, grazing, resting and normal-less ones among them: the
// pair's momentum is kept, g'.n = -e g.n, g_t is scaled by b (sticking) or shortened by
// mu_c (1+e) |g.n| (sliding), and the pair loses exactly lambda(gamma) of its relative energy.
static void test_impacts_conserve_momentum_and_lose_walton_energy(void**) {
    std::mt19937_64 random(30);
    std::uniform_real_distribution<double> unit(0, 1);
    long sticking = 0, sliding = 0;
    for (int i = 0; i < 120000; ++i) {
        const CollisionLaw law(unit(random), unit(random), i % 5 == 0 ? 0.0 : 2.0 * unit(random), 3);
        V3 c1 = gaussian(random), c2 = gaussian(random), n = gaussian(random);
        switch (i % 6) {
            case 1: n = c1 - c2; break;                              // head-on
            case 2: n = (c1 - c2).cross(gaussian(random)); break;    // grazing
            case 3: c2 = c1; break;                                  // no relative velocity
            case 4: n = V3::Zero(); break;                           // no normal: head-on
            default: break;
        }
        const Pair<3> after = collide_with_normal<3>(c1, c2, n, law);
        const double scale = c1.norm() + c2.norm() + 1;
        assert_true(((after.first + after.second) - (c1 + c2)).norm() <= 1e-15 * scale);
        const V3 g = c1 - c2, g_after = after.first - after.second;
        if (g.norm() == 0) {
            assert_true(after.first == c1 && after.second == c2);
            continue;
        }
        const V3 u = n.norm() > 0 ? V3(n / n.norm()) : V3(g / g.norm());
        const double gn = g.dot(u);
        const V3 gt = g - gn * u, gt_after = g_after - g_after.dot(u) * u;
        assert_true(std::fabs(g_after.dot(u) + law.restitution * gn) <= 1e-13 * g.norm());
        const bool sticks = gt.norm() <= law.critical_tangent * std::fabs(gn);
        (sticks ? sticking : sliding) += 1;
        const double b = (5 - 2 * law.tangential_restitution) / 7;
        const V3 expected_gt = sticks ? V3(b * gt)
                                      : V3(gt * (1 - law.friction * (1 + law.restitution) * std::fabs(gn) / gt.norm()));
        assert_true((gt_after - expected_gt).norm() <= 1e-13 * g.norm());
        const double s = gt.norm() / g.norm(), c = std::fabs(gn) / g.norm();
        const double lost = 1 - g_after.squaredNorm() / g.squaredNorm();
        assert_true(std::fabs(lost - walton_loss(law, s, c)) <= 1e-12);
        // the pair's kinetic energy (unit masses) falls by exactly |g|^2/4 of that fraction
        const double drop = 0.5 * (c1.squaredNorm() + c2.squaredNorm() - after.first.squaredNorm() -
                                   after.second.squaredNorm());
        assert_true(std::fabs(drop - 0.25 * lost * g.squaredNorm()) <= 1e-13 * scale * scale);
        assert_true(lost >= -1e-15);
    }
    print_message("3-D impacts: %ld sliding, %ld sticking: momentum kept, Walton's loss exact\n", sliding, sticking);
    assert_true(sliding > 10000 && sticking > 10000);
}

// A ratio estimate sum a / sum b over samples, with its standard error from
// sum (a - r b)^2 = sum a^2 - 2 r sum a b + r^2 sum b^2.
struct Ratio {
    double a = 0, b = 0, aa = 0, ab = 0, bb = 0;
    void add(double x, double y) {
        a += x;
        b += y;
        aa += x * x;
        ab += x * y;
        bb += y * y;
    }
    double value() const { return a / b; }
    double error() const {
        const double r = value();
        return std::sqrt(std::max(aa - 2 * r * ab + r * r * bb, 0.0)) / b;
    }
};

struct MonteCarlo {
    Ratio loss;       // energy-weighted lambda-bar: sum |g|^3 lambda / sum |g|^3
    Ratio weighted;   // collision-weighted <|g|^2>: sum |g|^3 / sum |g|
    double mean_speed = 0;  // <|g|>
};

// Random impacts of a Maxwellian gas at theta = 1 (every velocity component N(0, 1)): relative
// velocity g = c1 - c2, impact point uniform over the disc of radius d = 1 normal to g (drawn by
// rejection from the square), normal n = -sqrt(1 - r^2) g/|g| + x e1 + y e2. An impact happens at
// a rate proportional to |g| and costs lambda |g|^2/4, so each is weighted with |g|^3.
static MonteCarlo monte_carlo(const CollisionLaw& law, int impacts, std::mt19937_64& random) {
    std::uniform_real_distribution<double> square(-1, 1);
    MonteCarlo result;
    for (int i = 0; i < impacts; ++i) {
        const V3 g = gaussian(random) - gaussian(random);
        const double speed = g.norm();
        const V3 along = g / speed;
        const V3 e1 = along.cross(std::fabs(along[0]) < 0.9 ? V3::UnitX() : V3::UnitY()).normalized();
        const V3 e2 = along.cross(e1);
        double x, y;
        do {
            x = square(random);
            y = square(random);
        } while (x * x + y * y >= 1);
        const V3 n = -std::sqrt(1 - x * x - y * y) * along + x * e1 + y * e2;
        const V3 dv = walton_impulse<3>(g, n, 1.0, law);
        const double loss = 1 - (g + 2.0 * dv).squaredNorm() / (speed * speed);
        const double weight = speed * speed * speed;
        result.loss.add(weight * loss, weight);
        result.weighted.add(weight, speed);
        result.mean_speed += speed / impacts;
    }
    return result;
}

// lambda-bar over u = sin^2(gamma) uniform on [0, 1], by the midpoint rule on Walton's impulse.
static double quadrature_mean_loss_3d(const CollisionLaw& law) {
    const int points = 200000;
    const V3 g(1.0, 0.0, 0.0);
    double sum = 0;
    for (int i = 0; i < points; ++i) {
        const double u = (i + 0.5) / points, s = std::sqrt(u);
        const V3 n(std::sqrt(1 - u), s * 0.6, s * 0.8);
        sum += 1.0 - (g + 2.0 * walton_impulse<3>(g, n, 1.0, law)).squaredNorm();
    }
    return sum / points;
}

static void test_mean_loss_3d_monte_carlo(void**) {
    std::mt19937_64 random(31);
    const double laws[][3] = {{0.8, 0.1, 0.1}, {0.9, 0.5, 0.0}, {0.5, 0.3, 0.5}, {1.0, 1.0, 0.05}, {0.3, 0.0, 2.0}};
    for (const auto& p : laws) {
        const CollisionLaw law(p[0], p[1], p[2], 3);
        const MonteCarlo mc = monte_carlo(law, 400000, random);
        const double z = (mc.loss.value() - law.mean_loss) / mc.loss.error();
        print_message("e=%.2f beta=%.2f mu=%.2f: lambda-bar_3D = %.6f, Monte Carlo %.6f +- %.6f (%.2f se); "
                      "<|g|^3>/<|g|> = %.4f +- %.4f (8 theta), <|g|> = %.4f (4/sqrt(pi) = %.4f)\n",
                      p[0], p[1], p[2], law.mean_loss, mc.loss.value(), mc.loss.error(), z, mc.weighted.value(),
                      mc.weighted.error(), mc.mean_speed, 4 / std::sqrt(M_PI));
        assert_true(std::fabs(z) < 4);
        // the collision-weighted |g|^2 is 8 theta = 2 (D+1) theta, hence zeta = (2/3) lambda-bar omega
        assert_true(std::fabs(mc.weighted.value() - 8) < 4 * mc.weighted.error());
        assert_true(std::fabs(mc.mean_speed - 4 / std::sqrt(M_PI)) < 0.01);
    }
    // the closed form against a quadrature of Walton's impulse, over random laws
    std::uniform_real_distribution<double> unit(0, 1);
    for (int i = 0; i < 40; ++i) {
        const CollisionLaw law(unit(random), unit(random), i % 10 == 0 ? 50.0 : 1.5 * unit(random), 3);
        assert_true(std::fabs(law.mean_loss - quadrature_mean_loss_3d(law)) < 1e-6);
    }
    // frictionless: (1 - e^2)/2, and zeta = (1 - e^2) omega / 3; always sticking: 1 - e^2/2 - b^2/2
    const CollisionLaw smooth(0.9, 0.5, 0.0, 3);
    assert_true(std::fabs(smooth.mean_loss - 0.5 * (1 - 0.81)) < 1e-15);
    assert_true(std::fabs(cooling_rate<3>(smooth.mean_loss, 2.5) - (1 - 0.81) * 2.5 / 3) < 1e-15);
    const double b = (5 - 2 * 0.3) / 7.0;
    assert_true(std::fabs(CollisionLaw(0.7, 0.3, 1e9, 3).mean_loss - (1 - 0.49 / 2 - b * b / 2)) < 1e-9);
    // the 2-D law keeps its own average
    assert_true(std::fabs(CollisionLaw(0.9, 0.5, 0.0, 2).mean_loss - (2.0 / 3.0) * (1 - 0.81)) < 1e-15);
}

static void test_averaged_loses_exactly_mean_loss_3d(void**) {
    std::mt19937_64 random(32);
    for (int i = 0; i < 1000; ++i) {
        const CollisionLaw law(0.8, 0.1, 0.1 * (i % 7), 3);
        const V3 c1 = gaussian(random), c2 = gaussian(random);
        const Pair<3> after = collide_averaged<3>(c1, c2, law);
        assert_true(((after.first + after.second) - (c1 + c2)).norm() <= 1e-15 * (c1.norm() + c2.norm()));
        const double before = (c1 - c2).squaredNorm(), now = (after.first - after.second).squaredNorm();
        assert_true(std::fabs(1.0 - now / before - law.mean_loss) < 1e-14);
    }
}

static LumpMoments<3> random_lump(std::mt19937_64& random, double count) {
    LumpMoments<3> lump;
    lump.count = count;
    lump.mean = 0.1 * gaussian(random);
    Mat<3> root;
    for (int a = 0; a < 3; ++a) root.col(a) = 0.05 * gaussian(random);
    lump.covariance = root * root.transpose();  // a full, anisotropic covariance
    lump.rms_speed = std::sqrt(lump.mean.squaredNorm() + lump.covariance.trace());
    return lump;
}

static V3 momentum(const QuasiParticles<3>& quasi) {
    V3 total = V3::Zero();
    for (int k = 0; k < quasi.size; ++k) total += quasi.fraction[k] * quasi.velocity[k];
    return total;
}

static double temperature(const QuasiParticles<3>& quasi) {
    const V3 mean = momentum(quasi);
    double theta = 0;
    for (int k = 0; k < quasi.size; ++k) theta += quasi.fraction[k] * (quasi.velocity[k] - mean).squaredNorm();
    return theta / 3;
}

// The kinetic form on the 2D+1 = 7 quasi-particles of the conservative dispersion: momentum kept,
// theta+ = theta / (1 + zeta dt/2)^2 with zeta = (2/3) lambda-bar 4 sqrt(pi) n d^2 g0 sqrt(theta).
static void test_kinetic_form_exact_haff_factor_3d(void**) {
    std::mt19937_64 random(33);
    const double laws[][3] = {{0.9, 0.1, 0.0}, {0.8, 0.1, 0.1}, {0.5, 0.4, 1.0}};
    for (const auto& p : laws)
        for (double dt : {1e-3, 1.0, 1e3}) {
            const CollisionLaw law(p[0], p[1], p[2], 3);
            const double count = 50, density = 2e5, radial = 1.5;
            QuasiParticles<3> quasi = conservative_dispersion(random_lump(random, count));
            assert_true(quasi.size == 7);
            const V3 before = momentum(quasi);
            const double theta = temperature(quasi);
            Config config = collision_config(CollisionRate::Kinetic, ImpactNormal::Averaged);
            config.collision_model = CollisionModel::Kinetic;
            config.dt = dt;
            const Mat<3> unused = Mat<3>::Zero();
            const CollisionCell<3> cell{count, density, radial, V3::Zero(), &unused};
            const CollisionOutcome out = kinetic_collisions<3>(quasi, cell, config, law);
            const double omega = 4 * std::sqrt(M_PI) * density * 0.004 * 0.004 * radial * std::sqrt(theta);
            const double zeta = (2.0 / 3.0) * law.mean_loss * omega;
            const double theta_after = temperature(quasi);
            assert_true((momentum(quasi) - before).norm() < 1e-15);
            assert_true(std::fabs(theta_after - theta / std::pow(1 + 0.5 * zeta * dt, 2)) < 1e-13 * theta);
            assert_true(std::fabs(out.colliding - count * omega * dt) < 1e-12 * count * omega * dt);
            const double work = -1.5 * count * config.particle_mass * (theta - theta_after);
            assert_true(out.work <= 0 && std::fabs(out.work - work) < 1e-9 * std::fabs(work));
        }
}

static QuasiParticles<3> paper_lump(std::mt19937_64& random, double count, Mat<3>& covariance) {
    const LumpMoments<3> lump = random_lump(random, count);
    covariance = lump.covariance;
    return paper_dispersion(lump);
}

// The paper's procedure in 3-D: N_c = [3.8] V dt with n per volume, the same for both rate
// readings, capped at N; the colliding pair keeps its momentum and the split moves it by exactly
// N_c [(c1 + c2)/2 - sum q_k c_k] (docs/model.md §4.1); the energy change is the collision work.
static void test_paper_procedure_3d(void**) {
    std::mt19937_64 random(34);
    const CollisionLaw law(0.8, 0.1, 0.1, 3);
    const double count = 10, radial = 2.0;
    for (double density : {1e3, 1e6, 1e12})  // from few collisions to N_c >> N (capped)
        for (ImpactNormal normal : {ImpactNormal::Paper, ImpactNormal::Averaged})
            for (const V3& hint : {V3(0.3, -0.9, 0.2), V3(V3::Zero())}) {
                Mat<3> covariance;
                const QuasiParticles<3> start = paper_lump(random, count, covariance);
                const CollisionCell<3> cell{count, density, radial, hint, &covariance};
                QuasiParticles<3> quasi = start, other = start;
                const Config config = collision_config(CollisionRate::Paper, normal);
                const CollisionOutcome out = paper_collisions<3>(quasi, cell, config, law, count / density);
                const CollisionOutcome same = paper_collisions<3>(
                    other, cell, collision_config(CollisionRate::Kinetic, normal), law, count / density);
                assert_true(out.colliding == same.colliding && out.work == same.work);
                for (int k = 0; k < 5; ++k) assert_true(quasi.velocity[k] == other.velocity[k]);
                const double theta = covariance.trace() / 3;
                const double predicted =
                    4 * density * density * 0.004 * 0.004 * radial * std::sqrt(M_PI * theta) * (count / density);
                assert_true(std::fabs(out.colliding - std::min(predicted, count)) <= 1e-13 * count);
                assert_true(out.colliding > 0 && out.colliding <= count && out.work <= 0);
                if (density == 1e12) assert_true(out.colliding == count && quasi.fraction[0] == 0);
                double total = 0;
                for (int k = 0; k < 5; ++k) total += quasi.fraction[k];
                assert_true(quasi.size == 5 && std::fabs(total - 1) < 1e-15);
                const V3 c1 = start.velocity[1], c2 = start.velocity[2];
                const double share = out.colliding / count;
                const V3 pair = quasi.fraction[3] * quasi.velocity[3] + quasi.fraction[4] * quasi.velocity[4];
                assert_true((pair - 0.5 * share * (c1 + c2)).norm() < 1e-15);
                const V3 moved = share * (0.5 * (c1 + c2) - momentum(start));
                assert_true((momentum(quasi) - momentum(start) - moved).norm() < 1e-15);
                double e0 = 0, e1 = 0;
                for (int k = 0; k < 3; ++k) e0 += start.fraction[k] * start.velocity[k].squaredNorm();
                for (int k = 0; k < 5; ++k) e1 += quasi.fraction[k] * quasi.velocity[k].squaredNorm();
                assert_true(std::fabs(0.5 * config.particle_mass * count * (e1 - e0) - out.work) <=
                            1e-12 * config.particle_mass * e0);
            }
}

// [3.19] from 3-D offsets: n ~ 2 N^1 ds_1 - sum N^i ds_i, normalised; zero where it vanishes.
static void test_impact_normal_from_3d_offsets(void**) {
    PieceSums<3> sums;
    NormalSums<3> largest;
    const double counts[] = {2, 5, 3};
    const V3 offsets[] = {V3(0.1, -0.2, 0.3), V3(-0.05, 0.1, 0.02), V3(0.2, 0.2, -0.1)};
    for (int i = 0; i < 3; ++i) {
        sums.add(counts[i], V3::Zero(), offsets[i]);
        largest.add(counts[i], offsets[i]);
    }
    const V3 expected = 5 * offsets[1] - 2 * offsets[0] - 3 * offsets[2];
    assert_true((largest.normal(sums) - expected.normalized()).norm() < 1e-15);
    // two equal pieces from the same offset: 2 N ds - 2 N ds = 0, no normal (head-on)
    PieceSums<3> pair;
    NormalSums<3> equal;
    for (int i = 0; i < 2; ++i) {
        pair.add(4, V3(0.1 * i, 0, 0), offsets[0]);
        equal.add(4, offsets[0]);
    }
    assert_true(equal.normal(pair) == V3::Zero());
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_impacts_conserve_momentum_and_lose_walton_energy),
        cmocka_unit_test(test_mean_loss_3d_monte_carlo),
        cmocka_unit_test(test_averaged_loses_exactly_mean_loss_3d),
        cmocka_unit_test(test_kinetic_form_exact_haff_factor_3d),
        cmocka_unit_test(test_paper_procedure_3d),
        cmocka_unit_test(test_impact_normal_from_3d_offsets),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
