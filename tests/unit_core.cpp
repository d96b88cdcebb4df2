// Unit tests of the physics internals, stage by stage: displacement [2.10], boundaries,
// recombination [2.11-2.15] and dispersion [2.16-2.18], forces [2.8-2.9].
#include "base/cube_root.hpp"
#include "model/boundaries.hpp"
#include "model/dispersion.hpp"
#include "model/forces.hpp"
#include "model/kick_batch.hpp"
#include "model/piece_sums.hpp"
#include "model/recombination.hpp"
#include "unit_sums_support.hpp"

#include <Eigen/Eigenvalues>

#include <cmath>
#include <cerrno>
#include <cstring>
#include <memory>
#include <vector>

#include <sys/mman.h>
#include <unistd.h>
#include <random>

// cmocka.h last: its macros (fail, ...) would clash with the C++ headers
#include <csetjmp>
#include <cstdarg>
#include <cstddef>
#include <cstdint>
extern "C" {
#include <cmocka.h>  // Debian's cmocka 1.1 header has no extern "C" of its own
}

using namespace lpm;
using V2 = Vec<2>;

static V2 v2(double x, double y) { return V2(x, y); }

// ---- displacement [2.10] --------------------------------------------------------------------

static void test_displacement_matches_nearest_centre(void**) {
    std::mt19937_64 random(1);
    std::uniform_real_distribution<double> offset(-0.5, 0.5), jump(-40, 40);
    const double h = 0.37;
    for (int i = 0; i < 200000; ++i) {
        double ds = offset(random) * h;
        if (ds >= 0.5 * h) ds = -0.5 * h;
        const double s = jump(random) * h;
        const AxisLanding landing = displace_axis(ds, s, h);
        // the offset is in [-h/2, h/2) and the landing point is where the centroid went
        assert_true(landing.offset >= -0.5 * h && landing.offset < 0.5 * h);
        assert_true(landing.shift == std::floor(landing.shift));
        const double moved = landing.shift * h + landing.offset;
        assert_true(std::fabs(moved - (ds + s)) <= 1e-13 * (1 + std::fabs(s)));
    }
    // ties go upward: from the centre, exactly half a cell lands at the lower face of the next cell
    const AxisLanding half = displace_axis(0.0, 0.5, 1.0);
    assert_true(half.shift == 1 && half.offset == -0.5);
    const AxisLanding back = displace_axis(0.0, -0.5, 1.0);
    assert_true(back.shift == 0 && back.offset == -0.5);
    const AxisLanding none = displace_axis(0.25, 0.0, 1.0);
    assert_true(none.shift == 0 && none.offset == 0.25);
}

// The fast paths claim the same bits as the general formulas: exact_floor against std::floor,
// displace_axis (its comparisons for moves under half a cell) against [2.10] as written
// (displace_axis_general, whose floors exact_floor is checked against here first).
static bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

static void test_fast_paths_keep_the_bits(void**) {
    std::mt19937_64 random(7);
    std::uniform_real_distribution<double> unit(-1, 1), exponent(-30, 60);
    const double specials[] = {0.0, -0.0, 0.5, -0.5, 1.0, -1.0, 4503599627370496.0, -4503599627370497.0,
                               1e300, -1e300, INFINITY, -INFINITY, 2.5, -2.5, std::nextafter(1.0, 0.0),
                               std::nextafter(-1.0, 0.0), 9.2e18, -9.3e18};
    for (double x : specials) assert_true(same_bits(exact_floor(x), std::floor(x)));
    assert_true(std::isnan(exact_floor(NAN)));
    for (int i = 0; i < 400000; ++i) {
        const double x = unit(random) * std::pow(2.0, exponent(random));
        if (!same_bits(exact_floor(x), std::floor(x))) fail_msg("exact_floor(%a) = %a, floor = %a", x, exact_floor(x), std::floor(x));
    }
    // moves of every size, offsets anywhere in the cell, near the fast path's margins too
    const double h = 0.37;
    for (int i = 0; i < 400000; ++i) {
        double ds = 0.5 * h * unit(random);
        double s = h * (i % 4 == 0 ? 0.49 + 0.02 * unit(random) : i % 4 == 1 ? 0.6 * unit(random) : 3.0 * unit(random));
        if (i % 7 == 0) ds = 0.49 * h * (unit(random) > 0 ? 1 : -1) + 1e-3 * h * unit(random);
        if (i % 11 == 0) s = -s;
        const AxisLanding fast = displace_axis(ds, s, h), general = displace_axis_general(ds, s, h);
        if (!same_bits(fast.shift, general.shift) || !same_bits(fast.offset, general.offset))
            fail_msg("displace_axis(%a, %a, %a): (%a, %a) against (%a, %a)", ds, s, h, fast.shift, fast.offset,
                     general.shift, general.offset);
    }
}

// ---- boundaries ----------------------------------------------------------------------------

static Config lattice_config(Side xlo, Side xhi, Side ylo, Side yhi, double restitution) {
    Config config;
    config.cells = {9, 7, 1};
    config.spacing = {0.5, 0.25, 1};
    config.origin = {-1, 2, 0};
    config.side[0] = {xlo, xhi};
    config.side[1] = {ylo, yhi};
    config.wall_restitution = restitution;
    return config;
}

static void test_wall_reflects_with_restitution(void**) {
    // n = 4 cells of 1 m, wall above: from the centre of cell 3 (at 3.5) move +1.5: 1 m past the
    // wall at 4, mirrored back to 4 - r*1
    const std::array<Side, 2> sides{Side::Open, Side::Wall};
    AxisResult r = land_axis(3, 0.0, 1.5, 2.0, 4, 1.0, sides, 0.5);
    assert_true(r.inside && r.index == 3 && std::fabs(r.offset - 0.0) < 1e-15 && r.velocity == -1.0);
    // two walls, elastic: fold; 10 m up from 0.5 in a 4 m box: 10.5 -> 2L - ... = 2.5, one hit
    const std::array<Side, 2> walls{Side::Wall, Side::Wall};
    r = land_axis(0, 0.0, 10.0, 1.0, 4, 1.0, walls, 1.0);
    assert_true(r.inside && r.index == 2 && std::fabs(r.offset) < 1e-14 && r.velocity == 1.0);
    // the same with restitution < 1 follows the bounces one by one
    r = land_axis(0, 0.0, 10.0, 1.0, 4, 1.0, walls, 0.5);
    // 0.5 -> wall at 4 after 3.5 (6.5 left), back at 0.5 speed: 3.25 down -> 0.75
    assert_true(r.inside && r.index == 0 && std::fabs(r.offset - 0.25) < 1e-14 && r.velocity == -0.5);
    // restitution 0 sticks at the wall, inside the last cell
    r = land_axis(3, 0.0, 1.5, 2.0, 4, 1.0, sides, 0.0);
    assert_true(r.inside && r.index == 3 && r.offset < 0.5 && r.offset > 0.4999 && r.velocity == 0.0);
    // open below: leaves, at the fraction of the step where it crosses
    r = land_axis(0, 0.0, -2.0, -1.0, 4, 1.0, sides, 1.0);
    assert_true(!r.inside && r.exit_end == 0 && std::fabs(r.exit_fraction - 0.25) < 1e-15);
}

// With no solid cells, walking the path face by face must give what the per-axis rule gives.
static void test_walk_agrees_with_axis_rule(void**) {
    const Side kinds[] = {Side::Open, Side::Wall, Side::Periodic};
    std::mt19937_64 random(2);
    std::uniform_real_distribution<double> unit(0, 1);
    lpm::CellArray<std::uint8_t> solid(9 * 7, 0);
    const long no_solids = 0;
    long compared = 0, left = 0;
    for (Side xs : kinds)
        for (Side ys : kinds)
            for (double restitution : {1.0, 0.7}) {
                const Config config = lattice_config(xs, xs, ys, ys == Side::Periodic ? ys : Side::Wall, restitution);
                const Lattice<2> lattice(config);
                const Boundaries<2> boundaries(lattice, solid, no_solids);
                for (int i = 0; i < 4000; ++i) {
                    const std::array<long, 2> cell{static_cast<long>(unit(random) * 9),
                                                   static_cast<long>(unit(random) * 7)};
                    const V2 offset = v2((unit(random) - 0.5) * 0.5, (unit(random) - 0.5) * 0.25);
                    const V2 s = v2((unit(random) - 0.5) * 30, (unit(random) - 0.5) * 12);
                    const V2 v = s * 3;
                    const Landing<2> a = boundaries.land(cell, offset, s, v);
                    const Landing<2> b = boundaries.walk(cell, offset, s, v);
                    assert_int_equal(a.inside, b.inside);
                    if (!a.inside) {
                        assert_int_equal(a.exit_axis, b.exit_axis);
                        assert_int_equal(a.exit_end, b.exit_end);
                        ++left;
                        continue;
                    }
                    assert_int_equal(a.cell, b.cell);
                    assert_true((a.offset - b.offset).norm() < 1e-12);
                    assert_true((a.velocity - b.velocity).norm() < 1e-12 * v.norm());
                    ++compared;
                }
            }
    print_message("walk = axis rule for %ld landings, %ld exits\n", compared, left);
}

static void test_solid_cell_reflects(void**) {
    const Config config = lattice_config(Side::Wall, Side::Wall, Side::Wall, Side::Wall, 1.0);
    const Lattice<2> lattice(config);
    lpm::CellArray<std::uint8_t> solid(9 * 7, 0);
    solid[lattice.index({5, 3})] = 1;
    const long solid_cells = 1;
    const Boundaries<2> boundaries(lattice, solid, solid_cells);
    // from the centre of (3, 3) move 1.5 m in x: 0.75 m to the face of (5, 3), mirrored back
    const Landing<2> hit = boundaries.land({3, 3}, v2(0, 0), v2(1.5, 0), v2(1, 0.0));
    assert_true(hit.inside);
    assert_int_equal(hit.cell, lattice.index({3, 3}));
    assert_true(std::fabs(hit.offset[0] - 0.0) < 1e-15 && hit.velocity[0] == -1.0);
    // passing beside it is not affected
    const Landing<2> beside = boundaries.land({3, 4}, v2(0, 0), v2(1.5, 0), v2(1, 0));
    assert_int_equal(beside.cell, lattice.index({6, 4}));
    assert_true(beside.velocity[0] == 1.0);
}

// ---- recombination and dispersion [2.11-2.18] ------------------------------------------------

static const V2 kHalf = v2(0.5, 0.5);

static void test_identical_pieces_exact(void**) {
    PieceSums<2> sums;
    const V2 v = v2(0.1234567, -7.654321);
    for (double n : {0.3, 1.7, 1e-9, 4e6}) sums.add(n, v, v2(0.1, -0.2));
    const LumpMoments<2> lump = finish(sums, kHalf);
    assert_true(lump.mean == v && lump.covariance.isZero(0) && lump.rms_speed == v.norm());
    const QuasiParticles<2> quasi = paper_dispersion(lump);
    for (int k = 0; k < 3; ++k) assert_true(quasi.velocity[k] == v);
    assert_true(quasi.lump_velocity == v);
    assert_true(lump.offset == v2(0.1, -0.2));
}

static void test_empty_and_zero_pieces(void**) {
    PieceSums<2> sums;
    sums.add(0.0, v2(5, 5), v2(0.3, 0.3));  // a piece without particles sets no reference
    LumpMoments<2> lump = finish(sums, kHalf);
    assert_true(lump.count == 0 && lump.mean.isZero(0) && lump.offset.isZero(0));
    QuasiParticles<2> quasi = paper_dispersion(lump);
    for (int k = 0; k < 3; ++k) assert_true(quasi.fraction[k] == 0 && quasi.velocity[k].isZero(0));
    sums.add(2.0, v2(0, 0), v2(0.1, 0));
    sums.add(1.0, v2(0, 0), v2(-0.2, 0));
    lump = finish(sums, kHalf);
    quasi = paper_dispersion(lump);
    for (int k = 0; k < 3; ++k) assert_true(quasi.fraction[k] == 1.0 / 3 && quasi.velocity[k].isZero(0));
    assert_true(std::fabs(lump.offset[0]) < 1e-16);
}

static void test_zero_mean_velocity_exact(void**) {
    PieceSums<2> sums;
    sums.add(1.0, v2(3, 4), v2(0, 0));
    sums.add(1.0, v2(-3, -4), v2(0, 0));
    const LumpMoments<2> lump = finish(sums, kHalf);
    assert_true(lump.mean.isZero(0) && lump.rms_speed == 5.0);
    const QuasiParticles<2> quasi = paper_dispersion(lump);
    assert_true(quasi.fraction[0] == 0 && quasi.fraction[1] == 0.5 && quasi.fraction[2] == 0.5);
    assert_true(quasi.lump_velocity.isZero(0));
    // c1,2 = +-|V| sigma/|sigma|, sigma = (3, 4)
    assert_true((quasi.velocity[1] - v2(3, 4)).norm() < 1e-15 && (quasi.velocity[2] + v2(3, 4)).norm() < 1e-15);
}

// A direction with |c_k| = 0 gets q_k = 0 and the others are renormalised.
static void test_vanishing_direction(void**) {
    LumpMoments<2> lump;
    lump.count = 3;
    lump.mean = v2(0.6, 0.8);  // |v-bar| = 1
    lump.rms_speed = 1.25;     // V = (0.75, 1.0)
    lump.covariance.setZero();
    lump.covariance(0, 0) = 0.75 * 0.75;
    lump.covariance(1, 1) = 1.0;  // sigma = V exactly, so c2 = V - sigma = 0
    const QuasiParticles<2> quasi = paper_dispersion(lump);
    assert_true(quasi.fraction[2] == 0.0 && quasi.velocity[2].isZero(0));
    // |c0|^2 = 1.5625, |c1|^2 = 4 * 1.5625: q = (1/5, 4/5, 0)
    assert_true(std::fabs(quasi.fraction[0] - 0.2) < 1e-16 && std::fabs(quasi.fraction[1] - 0.8) < 1e-16);
    for (int k = 0; k < 2; ++k) assert_true(std::fabs(quasi.velocity[k].norm() - 1.25) < 1e-15);
}

static void test_paper_dispersion_keeps_energy(void**) {
    std::mt19937_64 random(3);
    std::normal_distribution<double> normal(0, 1);
    for (int trial = 0; trial < 2000; ++trial) {
        PieceSums<2> sums;
        double n = 0, energy = 0;
        for (int i = 0; i < 1 + trial % 17; ++i) {
            const double m = std::exp(normal(random));
            const V2 v = v2(normal(random), normal(random)) + v2(0.3, -0.1);
            sums.add(m, v, v2(0, 0));
            n += m;
            energy += m * v.squaredNorm();
        }
        const LumpMoments<2> lump = finish(sums, kHalf);
        const QuasiParticles<2> quasi = paper_dispersion(lump);
        double kept = 0, total = 0;
        for (int k = 0; k < quasi.size; ++k) {
            kept += quasi.fraction[k] * quasi.velocity[k].squaredNorm();
            total += quasi.fraction[k];
        }
        assert_true(std::fabs(lump.count - n) <= 1e-14 * n);  // N = sum N^i
        assert_true(std::fabs(total - 1) < 1e-15);
        assert_true(std::fabs(lump.count * kept - energy) <= 1e-13 * energy);
        // [2.16]: c1 - V = sigma lies in the +x,+y quadrant (before rescaling)
        assert_true(lump.covariance(0, 0) >= 0 && lump.covariance(1, 1) >= 0);
    }
}

static void test_conservative_dispersion_moments(void**) {
    std::mt19937_64 random(4);
    std::normal_distribution<double> normal(0, 1);
    for (int trial = 0; trial < 2000; ++trial) {
        PieceSums<2> sums;
        for (int i = 0; i < 2 + trial % 9; ++i)
            sums.add(std::exp(normal(random)), v2(normal(random), 0.5 * normal(random) + normal(random)), v2(0, 0));
        const LumpMoments<2> lump = finish(sums, kHalf);
        const QuasiParticles<2> quasi =
            conservative_dispersion(lump, trial % 2 ? SigmaAxes::Symmetric : SigmaAxes::Principal);
        assert_int_equal(quasi.size, 5);
        V2 mean = V2::Zero();
        Mat<2> covariance = Mat<2>::Zero();
        for (int k = 0; k < 5; ++k) mean += quasi.fraction[k] * quasi.velocity[k];
        for (int k = 0; k < 5; ++k) {
            const V2 d = quasi.velocity[k] - lump.mean;
            covariance += quasi.fraction[k] * d * d.transpose();
        }
        const double scale = 1 + lump.mean.squaredNorm() + lump.covariance.trace();
        assert_true((mean - lump.mean).norm() < 1e-14 * std::sqrt(scale));
        assert_true((covariance - lump.covariance).norm() < 1e-13 * scale);
    }
}

// dispersion.axes = symmetric: the points follow Sigma^(1/2), which is continuous in Sigma: two
// nearly isotropic spreads that differ by 1e-9 give points 1e-9 apart (their eigenvectors differ by
// an arbitrary rotation), and a diagonal Sigma gives points on the lattice axes.
static void test_symmetric_sigma_points(void**) {
    LumpMoments<2> a{}, b{};
    a.count = b.count = 10;
    a.mean = b.mean = v2(0.3, -0.1);
    a.covariance << 1.0, 1e-9, 1e-9, 1.0 + 1e-9;
    b.covariance << 1.0 + 1e-9, -1e-9, -1e-9, 1.0;
    const QuasiParticles<2> qa = conservative_dispersion(a, SigmaAxes::Symmetric);
    const QuasiParticles<2> qb = conservative_dispersion(b, SigmaAxes::Symmetric);
    for (int k = 0; k < 5; ++k) assert_true((qa.velocity[k] - qb.velocity[k]).norm() < 1e-8);
    LumpMoments<2> diagonal = a;
    diagonal.covariance << 4.0, 0.0, 0.0, 0.25;
    const QuasiParticles<2> q = conservative_dispersion(diagonal, SigmaAxes::Symmetric);
    const double s = std::sqrt(2.5);  // sqrt((2D+1)/2)
    assert_true((q.velocity[1] - diagonal.mean - v2(2 * s, 0)).norm() < 1e-14);
    assert_true((q.velocity[3] - diagonal.mean - v2(0, 0.5 * s)).norm() < 1e-14);
}

// ---- forces [2.8, 2.9] ------------------------------------------------------------------------

static void test_relaxation_factors(void**) {
    for (double x : {1e-12, 1e-6, 1e-3, 0.1, 0.49, 0.5, 1.0, 30.0, 1e4}) {
        const RelaxationFactors f = relaxation_factors(x);
        // reference: the series sum_{n>=2} (-x)^n/n! in long double where it converges fast,
        // the closed form in long double beyond
        long double series = 0, term = static_cast<long double>(x) * x / 2;
        for (int n = 3; n < 80; ++n) {
            series += term;
            term *= -static_cast<long double>(x) / n;
        }
        const long double xl = x;
        const double reference = static_cast<double>(x < 2 ? series : xl - 1 + std::exp(-xl));
        if (!(std::fabs(f.lag - reference) <= 2e-15 * reference))
            fail_msg("x = %g: lag %.17g, reference %.17g", x, f.lag, reference);
        assert_true(std::fabs(f.decay - static_cast<double>(-std::expm1(-xl))) <= 1e-16);
    }
}

// The 2-D closed form of symmetric_eigen against Eigen's solver: the same eigenvalues to
// round-off, orthonormal eigenvectors with A v = lambda v, on random, diagonal, isotropic and
// nearly degenerate matrices.
// cube_root (base/cube_root.hpp) against the C library's cbrt: under glibc, whose operations it
// repeats, bit for bit; elsewhere within 2 ulps. Uniform draws in [0, 1) (the radial function's
// arguments), random bit patterns (every exponent, both signs, inf and NaN), subnormals, zeros.
static void test_cube_root_is_cbrt(void**) {
    std::mt19937_64 random(11);
    std::uniform_real_distribution<double> unit_interval(0.0, 1.0);
    long differing = 0, checked = 0;
    const auto check = [&](double x) {
        const double ours = cube_root(x), theirs = std::cbrt(x);
        ++checked;
        if (std::isnan(ours) && std::isnan(theirs)) return;
#ifdef __GLIBC__
        const bool same = std::memcmp(&ours, &theirs, sizeof ours) == 0;
#else
        const bool same = std::fabs(ours - theirs) <= 2 * std::fabs(std::nextafter(theirs, 0.0) - theirs);
#endif
        if (!same && differing++ < 3) print_error("cbrt(%a): %a (cube_root) vs %a\n", x, ours, theirs);
    };
    for (int i = 0; i < 200000; ++i) {
        check(unit_interval(random));
        const std::uint64_t bits = random();
        double x;
        std::memcpy(&x, &bits, sizeof x);
        check(x);
        const std::uint64_t subnormal_bits = bits & ((std::uint64_t{1} << 52) - 1);
        std::memcpy(&x, &subnormal_bits, sizeof x);
        check(-x);
    }
    for (const double x : {0.0, -0.0, 1.0, 8.0, -27.0, 0x1p-1074, 0x1p-1022, 0x1.fffffffffffffp1023, double(INFINITY),
                           -double(INFINITY), double(NAN)})
        check(x);
    if (differing) fail_msg("%ld of %ld cube roots differ from cbrt's", differing, checked);
}

static void test_symmetric_eigen_2d(void**) {
    std::mt19937_64 random(7);
    std::uniform_real_distribution<double> entry(-1, 1);
    for (int i = 0; i < 20000; ++i) {
        Mat<2> a;
        const int kind = i % 4;
        const double x = entry(random), y = entry(random), z = entry(random);
        if (kind == 0) a << x * x + z * z, x * y, x * y, y * y + z * z;
        if (kind == 1) a << std::fabs(x), 0, 0, std::fabs(y);
        if (kind == 2) a << std::fabs(x), 0, 0, std::fabs(x);
        if (kind == 3) a << 1 + 1e-13 * x, 1e-14 * y, 1e-14 * y, 1 + 1e-13 * z;
        Vec<2> values;
        Mat<2> vectors;
        symmetric_eigen<2>(a, values, vectors);
        Eigen::SelfAdjointEigenSolver<Mat<2>> reference(a);
        const double scale = a.norm();
        assert_true(values[0] <= values[1]);
        for (int k = 0; k < 2; ++k) {
            assert_true(std::fabs(values[k] - reference.eigenvalues()[k]) <= 1e-14 * scale);
            assert_true((a * vectors.col(k) - values[k] * vectors.col(k)).norm() <= 1e-14 * scale);
        }
        assert_true((vectors.transpose() * vectors - Mat<2>::Identity()).norm() <= 1e-15);
    }
}

// The cyclic Jacobi method of symmetric_eigen<3> against Eigen's solver, over random covariances
// and the hard kinds: nearly equal eigenvalues, rank 1, eigenvalues 30 orders of magnitude apart,
// a diagonal matrix: the same eigenvalues to round-off, residuals and orthonormality at round-off,
// ascending; and a sixth sweep changes no bit (kJacobiSweeps is enough).
static void test_symmetric_eigen_3d(void**) {
    std::mt19937_64 random(11);
    std::normal_distribution<double> normal(0, 1);
    int unchanged = 0;
    for (int i = 0; i < 50000; ++i) {
        Mat<3> x, a;
        for (int k = 0; k < 9; ++k) x(k) = normal(random);
        const int kind = i % 5;
        if (kind == 0) a = x * x.transpose();
        else {
            const Mat<3> q = Eigen::HouseholderQR<Mat<3>>(x).householderQ();
            Vec<3> l(std::exp(3 * normal(random)), 1, 1);
            if (kind == 1) l << 1, 1 + 1e-9 * normal(random), 1 + 1e-12 * normal(random);
            if (kind == 2) l << 0, 0, 1;
            if (kind == 3) l << 1e-20, 1, 1e10;
            a = q * l.asDiagonal() * q.transpose();
            a = (0.5 * (a + a.transpose())).eval();
        }
        if (i % 101 == 0) a = a.diagonal().asDiagonal();
        Vec<3> values;
        Mat<3> vectors;
        symmetric_eigen<3>(a, values, vectors);
        const Eigen::SelfAdjointEigenSolver<Mat<3>> reference(a);
        const double scale = a.norm();
        assert_true(values[0] <= values[1] && values[1] <= values[2]);
        for (int k = 0; k < 3; ++k) {
            if (!(std::fabs(values[k] - reference.eigenvalues()[k]) <= 4e-15 * scale))
                fail_msg("matrix %d: eigenvalue %d %.17g vs Eigen's %.17g", i, k, values[k], reference.eigenvalues()[k]);
            assert_true((a * vectors.col(k) - values[k] * vectors.col(k)).norm() <= 4e-15 * scale);
        }
        assert_true((vectors.transpose() * vectors - Mat<3>::Identity()).norm() <= 4e-15);
        double l5[3], v5[3][3], l6[3], v6[3][3];
        jacobi_eigen_3<kJacobiSweeps>(a(0, 0), a(1, 0), a(1, 1), a(2, 0), a(2, 1), a(2, 2), l5, v5);
        jacobi_eigen_3<kJacobiSweeps + 1>(a(0, 0), a(1, 0), a(1, 1), a(2, 0), a(2, 1), a(2, 2), l6, v6);
        unchanged += std::memcmp(l5, l6, sizeof l5) == 0 && std::memcmp(v5, v6, sizeof v5) == 0;
    }
    assert_int_equal(unchanged, 50000);
}

// ---- per-cell arrays (base/cell_array.hpp) ---------------------------------------------------

// Large arrays start zeroed, each at its own cache-line offset in its first page (so that one
// cell of many arrays does not share an L1 set), aligned for their elements, and are returned
// whole: growing, copying and freeing many of them keeps their contents.
static void test_cell_arrays_staggered(void**) {
    constexpr std::size_t n = 100000;  // 800 kB: mapped, not from the heap
    std::vector<CellArray<double>> arrays;
    for (int k = 0; k < 64; ++k) arrays.emplace_back(n);
    bool offsets[64] = {};
    int distinct = 0;
    for (int k = 0; k < 64; ++k) {
        const auto at = reinterpret_cast<std::uintptr_t>(arrays[static_cast<std::size_t>(k)].data());
        assert_int_equal(at % 64, 0);
        distinct += !offsets[at % 4096 / 64];
        offsets[at % 4096 / 64] = true;
        for (std::size_t c = 0; c < n; c += 997) assert_true(arrays[static_cast<std::size_t>(k)][c] == 0.0);
        arrays[static_cast<std::size_t>(k)][n - 1] = k;  // the last cell is inside the mapping
    }
    assert_int_equal(distinct, 64);  // 64 arrays made one after the other: every offset once
    CellArray<double> copy = arrays[5];
    copy.resize(2 * n);
    assert_true(copy[n - 1] == 5.0 && copy[2 * n - 1] == 0.0);
    std::vector<std::uintptr_t> mappings;  // where each array's mapping starts (its data's page)
    for (const auto& array : arrays) mappings.push_back(reinterpret_cast<std::uintptr_t>(array.data()) / 4096 * 4096);
    arrays.clear();
    release_kept_mappings();  // (base/kept_mappings.hpp keeps up to 64 MiB of them for reuse)
    assert_int_equal(kept_mapping_bytes(), 0);
    // every page of every mapping is gone (mincore fails with ENOMEM on an unmapped page)
    const std::size_t mapped = n * sizeof(double) + 4096;
    unsigned char resident = 0;
    for (std::uintptr_t start : mappings)
        for (std::uintptr_t page = start; page < start + mapped; page += 4096) {
            errno = 0;
            assert_int_equal(mincore(reinterpret_cast<void*>(page), 4096, &resident), -1);
            assert_int_equal(errno, ENOMEM);
        }
}

// A freed array's mapping is kept for the next array of its size (base/kept_mappings.hpp), all
// zeros again where it was written; one above the size limit is unmapped, and what is kept stays
// within its bound.
static void test_freed_mappings_kept_zeroed(void**) {
    release_kept_mappings();
    constexpr std::size_t n = 100000;  // 800 kB
    std::uintptr_t page = 0;
    {
        CellArray<double> written(n);
        for (std::size_t c = 0; c < n; c += 300) written[c] = 1.0 + static_cast<double>(c);  // every page
        written[n - 1] = -1;
        page = reinterpret_cast<std::uintptr_t>(written.data()) / 4096 * 4096;
    }
    assert_true(kept_mapping_bytes() >= n * sizeof(double) + 4096);
    {
        CellArray<double> reused(n);
        assert_int_equal(reinterpret_cast<std::uintptr_t>(reused.data()) / 4096 * 4096, page);
        assert_int_equal(kept_mapping_bytes(), 0);
        for (std::size_t c = 0; c < n; ++c)
            if (reused[c] != 0.0) fail_msg("a kept mapping holds %g at %zu", reused[c], c);
        const auto* bytes = reinterpret_cast<const unsigned char*>(page);  // the stagger's lines too
        for (std::size_t b = 0; b < n * sizeof(double) + 4096; ++b)
            if (bytes[b] != 0) fail_msg("byte %zu of a kept mapping is %d", b, bytes[b]);
    }
    {  // above kMaxKeptMapping: unmapped at once
        CellArray<double> large(kMaxKeptMapping / sizeof(double) + 1);
        large[0] = 1;
        page = reinterpret_cast<std::uintptr_t>(large.data()) / 4096 * 4096;
    }
    unsigned char resident = 0;
    errno = 0;
    assert_int_equal(mincore(reinterpret_cast<void*>(page), 4096, &resident), -1);
    assert_int_equal(errno, ENOMEM);
    {  // many arrays freed: at most kMaxKeptBytes kept, the newest
        std::vector<CellArray<double>> many;
        for (int k = 0; k < 100; ++k) many.emplace_back(std::size_t{1} << 17).front() = k;  // 1 MiB each
    }
    assert_true(kept_mapping_bytes() <= kMaxKeptBytes);
    assert_true(kept_mapping_bytes() >= kMaxKeptBytes / 2);
    release_kept_mappings();
    {  // freed as known zero (its owner cleared what it wrote): kept, and the next one takes it
        CellArray<double> cleared(n);
        cleared[12345] = 7;
        cleared[12345] = 0;
        page = reinterpret_cast<std::uintptr_t>(cleared.data()) / 4096 * 4096;
        free_zeroed(cleared);
        assert_true(cleared.empty());
        assert_true(kept_mapping_bytes() >= n * sizeof(double) + 4096);
        assert_false(deallocating_zeroed);
        CellArray<double> reused(n);
        assert_int_equal(reinterpret_cast<std::uintptr_t>(reused.data()) / 4096 * 4096, page);
        for (std::size_t c = 0; c < n; ++c)
            if (reused[c] != 0.0) fail_msg("a kept mapping holds %g at %zu", reused[c], c);
    }
    {  // an array freed as usual after it: scanned again (the flag is for free_zeroed's own array)
        CellArray<double> written(n);
        written[n / 2] = 3;
    }
    {
        CellArray<double> reused(n);
        assert_true(reused[n / 2] == 0.0);
    }
    release_kept_mappings();
}

// A scratch list's mapping (ScratchAllocator: the step's filed pieces) is kept as it is, for the
// next scratch list of its size only: a per-cell array of that mapping's size still gets zeros.
// Below 16 KiB a list is on the heap and keeps nothing.
static void test_scratch_mappings_kept_as_they_are(void**) {
    if (sysconf(_SC_PAGESIZE) != 4096) skip();  // (the sizes below are in 4 KiB pages)
    release_kept_mappings();
    using List = std::vector<double, ScratchAllocator<double>>;
    constexpr std::size_t n = 8704;  // 69632 bytes: 17 pages, the mapped size of a CellArray of 8192 doubles
    std::uintptr_t page = 0;
    {
        List written(n, 2.5);
        page = reinterpret_cast<std::uintptr_t>(written.data());
        assert_int_equal(page % 4096, 0);
    }
    assert_int_equal(kept_mapping_bytes(), 17 * 4096);
    {
        CellArray<double> array(8192);  // the same mapped size: not the scratch mapping
        assert_true(reinterpret_cast<std::uintptr_t>(array.data()) / 4096 * 4096 != page);
        for (double value : array) assert_true(value == 0.0);
    }
    release_kept_mappings();
    {
        List written(n, 2.5);
        page = reinterpret_cast<std::uintptr_t>(written.data());
    }
    assert_true(reinterpret_cast<const double*>(page)[n - 1] == 2.5);  // kept as it is: not zeroed
    {
        List reused;
        reused.reserve(n);
        assert_int_equal(reinterpret_cast<std::uintptr_t>(reused.data()), page);
        assert_int_equal(kept_mapping_bytes(), 0);
    }
    {  // a zeroed mapping of that size goes to a scratch list only when no scratch one is kept
        List written(n, 1.0);
        page = reinterpret_cast<std::uintptr_t>(written.data());
    }
    {
        CellArray<double> array(8192);
        array[0] = 3;
    }
    assert_int_equal(kept_mapping_bytes(), 2 * 17 * 4096);
    {
        List reused;
        reused.reserve(n);
        assert_int_equal(reinterpret_cast<std::uintptr_t>(reused.data()), page);  // the scratch one, not the newer
        assert_int_equal(kept_mapping_bytes(), 17 * 4096);
    }
    release_kept_mappings();
    {
        List small(1000, 1.0);  // 8000 bytes: the heap's
        (void)small;
    }
    assert_int_equal(kept_mapping_bytes(), 0);
}

// Bit for bit: a batch of cells (model/recombination.hpp, LumpBatch) against finish and
// paper_dispersion or conservative_dispersion (on the sigma axes `axes`) one cell at a time, in
// every compilation of the batch loop, over sums of
// random pieces and the edge cases (one piece, identical pieces, resting pieces, v-bar ~ 0 with a
// spread, offsets on a cell face, velocities whose squares overflow).
template <int D>
static void check_batch_against_one_cell(BatchCode code, bool conservative, SigmaAxes axes = SigmaAxes::Principal) {
    std::mt19937_64 random(29 + D);
    std::uniform_real_distribution<double> unit(-1.0, 1.0);
    Vec<D> spacing;
    for (int a = 0; a < D; ++a) spacing[a] = 0.1 * (a + 1);
    const Vec<D> half = 0.5 * spacing;
    std::vector<PieceSums<D>> cases;
    for (int c = 0; c < 300; ++c) {
        PieceSums<D> sums;
        const int pieces = c % 6;
        const int kind = (c / 6) % 8;
        for (int p = 0; p <= pieces; ++p) {
            Vec<D> v, ds;
            for (int a = 0; a < D; ++a) {
                v[a] = unit(random) * (kind == 1 ? 1e-3 : 2.0);
                ds[a] = unit(random) * half[a];
            }
            if (kind == 2) v.setZero();                              // at rest: |V| = 0
            if (kind == 3) { v.setZero(); v[0] = p % 2 ? 1.0 : -1.0; }  // v-bar = 0 with a spread
            if (kind == 4 && p > 0) v = sums.reference_velocity;     // identical velocities
            if (kind == 5) ds[0] = std::nextafter(half[0], 0.0);    // on the upper face
            if (kind == 6) ds[D - 1] = -half[D - 1];                 // on the lower face
            if (kind == 7 && p == pieces) v[0] = 1e155 * (p + 1);    // its square overflows
            sums.add(std::ldexp(1.0 + 0.5 * unit(random), p - 2), v, ds);
        }
        cases.push_back(sums);
    }
    int special = 0, unusable = 0, compared = 0;
    for (std::size_t first = 0; first < cases.size(); first += LumpBatch<D>::kSize) {
        LumpBatch<D> batch;
        batch.size = static_cast<int>(std::min<std::size_t>(LumpBatch<D>::kSize, cases.size() - first));
        for (int i = 0; i < batch.size; ++i) batch.load(i, cases[first + i]);
        batch.finish(half, conservative, axes, code);
        for (int i = 0; i < batch.size; ++i) {
            const LumpMoments<D> lump = finish(cases[first + i], half);
            const bool finite = std::isfinite(lump.count) && std::isfinite(lump.rms_speed) && lump.mean.allFinite() &&
                                lump.covariance.allFinite() && lump.offset.allFinite();
            assert_int_equal(batch.nonfinite[i] == 0, finite);
            const bool is_special = conservative ? !(lump.count > 0) || lump.covariance.diagonal().sum() == 0
                                                 : !(lump.count > 0) || lump.rms_speed == 0 ||
                                                       lump.mean.norm() <= 1e-12 * lump.rms_speed;
            if (finite) assert_int_equal(batch.special[i] == 1, is_special);
            special += finite && is_special;
            unusable += !finite;
            if (!finite || is_special) continue;  // the one-cell code recombines these
            const QuasiParticles<D> quasi =
                conservative ? conservative_dispersion(lump, axes) : paper_dispersion(lump);
            assert_int_equal(batch.quasi, quasi.size);
            const auto same = [&](double x, double y, const char* what) {
                if (std::memcmp(&x, &y, sizeof x) != 0) fail_msg("case %zu, %s: %.17g (batch) vs %.17g", first + i, what, x, y);
            };
            same(batch.count[i], lump.count, "count");
            for (int a = 0; a < D; ++a) {
                same(batch.mean[a][i], lump.mean[a], "mean");
                same(batch.offset[a][i], lump.offset[a], "offset");
                same(batch.lump_velocity[a][i], quasi.lump_velocity[a], "V");
                for (int b = 0; b < D; ++b) same(batch.covariance[a][b][i], lump.covariance(a, b), "Sigma");
            }
            for (int k = 0; k < quasi.size; ++k) {
                same(batch.fraction[k][i], quasi.fraction[k], "q_k");
                for (int a = 0; a < D; ++a) same(batch.quasi_velocity[k][a][i], quasi.velocity[k][a], "c_k");
            }
            ++compared;
        }
    }
    print_message("%d-D, %s dispersion%s, %s code: %d lumps the same bits, %d special, %d not finite\n", D,
                  conservative ? "conservative" : "paper's", axes == SigmaAxes::Symmetric ? " (symmetric root)" : "",
                  batch_build_name(code), compared, special, unusable);
    assert_true(compared > 150 && special > (conservative ? 10 : 20) && unusable > 5);
}

static void test_batch_recombination_keeps_the_bits(void**) {
    for (BatchCode code : {BatchCode::best, BatchCode::avx2, BatchCode::baseline}) {
        check_batch_against_one_cell<2>(code, false);
        check_batch_against_one_cell<3>(code, false);
        check_batch_against_one_cell<2>(code, true);  // one Jacobi rotation
        check_batch_against_one_cell<3>(code, true);  // the cyclic Jacobi method
        check_batch_against_one_cell<2>(code, true, SigmaAxes::Symmetric);
        check_batch_against_one_cell<3>(code, true, SigmaAxes::Symmetric);
    }
}

// KickBatch (model/kick_batch.hpp) against the one-piece code it stands for: kick (model/forces.hpp),
// CellStep::push's drag work and force on the fluid, and displace_axis (model/displacement.hpp)
// with the lattice's range, bit for bit, for every drag law, basis and work displacement, in both
// compilations. Cells whose pieces stay within a cell of the source must not be marked special;
// marked ones must hold a piece that leaves that case (a long jump, a side, a non-finite value).
// The kicks of `batch` read from arrays elsewhere (KickBatch::Sources, as for a run of a
// state's cells) against the batch's own arrays: the same outputs, bit for bit. The copy's own
// inputs are NaN, so that a field still read from them shows.
template <int D>
static void check_sources_read_in_place(const KickBatch<D>& batch, const KickParameters<D>& p, BatchCode code) {
    using Batch = KickBatch<D>;
    constexpr int n = Batch::kSize;
    std::vector<double> elsewhere;  // every input field, n lanes each, in Sources' order
    typename Batch::Sources own = batch.own_sources();
    const auto fields = [&](typename Batch::Sources& in, auto&& visit) {  // visit(const double*& lanes)
        visit(in.count);
        for (int a = 0; a < D; ++a) {
            visit(in.offset[a]);
            visit(in.lump_velocity[a]);
            visit(in.fluid[a]);
        }
        for (int k = 0; k < batch.quasi; ++k) {
            visit(in.fraction[k]);
            for (int a = 0; a < D; ++a) visit(in.velocity[k][a]);
        }
    };
    fields(own, [&](const double*& lanes) { elsewhere.insert(elsewhere.end(), lanes, lanes + n); });
    auto moved = std::make_unique<Batch>(batch);
    std::fill_n(moved->count, n, NAN);
    for (int a = 0; a < D; ++a)
        for (double* lanes : {moved->offset[a], moved->lump_velocity[a], moved->fluid[a]}) std::fill_n(lanes, n, NAN);
    for (int k = 0; k < batch.quasi; ++k) {
        std::fill_n(moved->fraction[k], n, NAN);
        for (int a = 0; a < D; ++a) std::fill_n(moved->velocity[k][a], n, NAN);
    }
    typename Batch::Sources in = moved->own_sources();
    std::size_t at = 0;
    fields(in, [&](const double*& source) {
        source = elsewhere.data() + at;
        at += n;
    });
    auto reference = std::make_unique<Batch>(batch);
    reference->kick_and_land(p, code);
    moved->kick_and_land(p, in, code);
    const auto same = [](const double* x, const double* y, int count, const char* what) {
        if (std::memcmp(x, y, static_cast<std::size_t>(count) * sizeof(double)) != 0)
            fail_msg("%s differs when the inputs are read elsewhere", what);
    };
    const int size = batch.size;
    for (int k = 0; k < batch.quasi; ++k) {
        same(moved->particles[k], reference->particles[k], size, "N");
        same(moved->target_shift[k], reference->target_shift[k], size, "target");
        for (int a = 0; a < D; ++a) {
            same(moved->landed_velocity[k][a], reference->landed_velocity[k][a], size, "velocity");
            same(moved->landed_offset[k][a], reference->landed_offset[k][a], size, "offset");
        }
    }
    same(moved->lowest_shift, reference->lowest_shift, batch.quasi, "lowest shift");
    same(moved->highest_shift, reference->highest_shift, batch.quasi, "highest shift");
    same(moved->gaps, reference->gaps, batch.quasi, "gaps");
    same(moved->special, reference->special, size, "special");
    same(moved->drag_work, reference->drag_work, size, "drag work");
    for (int a = 0; a < D; ++a) same(moved->fluid_force[a], reference->fluid_force[a], size, "force on the fluid");
}

template <int D>
static void check_kick_batch(BatchCode code, Integrator integrator, bool drag, bool quasi_basis, bool drag_part,
                             bool long_jumps) {
    std::mt19937_64 random(41 + D);
    std::uniform_real_distribution<double> unit(-1.0, 1.0);
    KickParameters<D> p;
    p.integrator = integrator;
    p.dt = 0.01;
    p.drag = drag_step(integrator, drag ? 0.05 : INFINITY, p.dt);
    p.quasi_basis = quasi_basis;
    p.work_of_drag_part = drag_part;
    p.particle_mass = 3e-6;
    for (int a = 0; a < D; ++a) {
        p.acceleration[a] = a == D - 1 ? -9.81 : 0.3;
        p.spacing[a] = 0.01 * (a + 1);
        p.cells[a] = 5 + a;
    }
    long stride[D];
    stride[0] = 1;
    for (int a = 1; a < D; ++a) stride[a] = stride[a - 1] * p.cells[a - 1];
    const auto same = [](double x, double y, const char* what, int c) {
        if (std::memcmp(&x, &y, sizeof x) != 0) fail_msg("cell %d, %s: %.17g (batch) vs %.17g", c, what, x, y);
    };
    int plain = 0, special = 0;
    for (int round = 0; round < 40; ++round) {
        KickBatch<D> batch;
        batch.long_jumps = long_jumps;
        batch.size = KickBatch<D>::kSize - round % 3;
        batch.quasi = 3 + round % 3;
        for (int i = 0; i < batch.size; ++i) {
            const int kind = (round * KickBatch<D>::kSize + i) % 9;
            batch.count[i] = kind == 8 ? 0.0 : std::ldexp(1.0 + unit(random), 8);
            for (int a = 0; a < D; ++a) {
                batch.coordinate[a][i] = static_cast<double>(random() % static_cast<unsigned long>(p.cells[a]));
                batch.offset[a][i] = 0.5 * p.spacing[a] * unit(random);
                if (kind == 1) batch.offset[a][i] = std::nextafter(0.5 * p.spacing[a], 0.0);  // on the upper face
                batch.lump_velocity[a][i] = 0.3 * unit(random);
                batch.fluid[a][i] = 0.2 * unit(random);
            }
            for (int k = 0; k < batch.quasi; ++k) {
                batch.fraction[k][i] = k == 2 && kind == 2 ? 0.0 : 0.25 * (1 + unit(random));  // a slot without a piece
                for (int a = 0; a < D; ++a) {
                    // mostly a fraction of a cell per step; kind 3: up to 0.8 or 2.5 cells; kind 4: at rest
                    const double speed = kind == 3 ? (i % 2 ? 80.0 : 250.0) * p.spacing[a] : 0.45 * p.spacing[a] / p.dt;
                    batch.velocity[k][a][i] = kind == 4 ? 0.0 : speed * unit(random);
                }
            }
            if (kind == 5) batch.velocity[0][0][i] = NAN;
            if (kind == 6) batch.velocity[1][D - 1][i] = INFINITY;
            if (kind == 7) batch.fraction[0][i] = -0.0;
        }
        check_sources_read_in_place(batch, p, code);
        batch.kick_and_land(p, code);
        for (int i = 0; i < batch.size; ++i) {
            double work = 0;
            Vec<D> force = Vec<D>::Zero();
            bool leaves = false;  // a piece that leaves the batch's case
            for (int k = 0; k < batch.quasi; ++k) {
                const double n = batch.count[i] * batch.fraction[k][i];
                same(batch.particles[k][i], n, "N", i);
                if (!(n > 0)) continue;
                Vec<D> c, lump, u, ds;
                for (int a = 0; a < D; ++a) {
                    c[a] = batch.velocity[k][a][i];
                    lump[a] = batch.lump_velocity[a][i];
                    u[a] = batch.fluid[a][i];
                    ds[a] = batch.offset[a][i];
                }
                const Kick<D> kicked = kick<D>(integrator, c, quasi_basis ? c : lump, u, p.acceleration, p.drag, p.dt);
                if (drag) {  // CellStep::push
                    const Vec<D> s = drag_part ? Vec<D>(kicked.displacement - c * p.dt) : kicked.displacement;
                    work += -(p.particle_mass * n / p.drag.tau) * (c - u).dot(s);
                    force -= p.particle_mass * n * kicked.drag_impulse / p.dt;
                }
                long shift_index = 0;
                for (int a = 0; a < D; ++a) {
                    const double s = kicked.displacement[a], h = p.spacing[a];
                    const double position = ds[a] + s;
                    // the common case's window; with long jumps, any jump below 2^30 cells
                    const bool window = long_jumps ? std::fabs(s) < 1073741824.0 * h
                                                   : std::fabs(s) < 0.49 * h &&
                                        (std::fabs(position) < 0.49 * h || (position >= 0.51 * h && position < 0.99 * h) ||
                                         (position <= -0.51 * h && position > -0.99 * h));
                    const AxisLanding moved = displace_axis(ds[a], s, h);
                    const double target = batch.coordinate[a][i] + moved.shift;
                    if (!window || !std::isfinite(kicked.velocity_change[a]) || target < 0 ||
                        target >= static_cast<double>(p.cells[a])) {
                        leaves = true;
                        continue;
                    }
                    if (batch.special[i] == 0) {
                        same(batch.landed_offset[k][a][i], moved.offset, "offset", i);
                        same(batch.landed_velocity[k][a][i], c[a] + kicked.velocity_change[a], "velocity", i);
                    }
                    shift_index += static_cast<long>(moved.shift) * stride[a];
                }
                if (!leaves && batch.special[i] == 0) same(batch.target_shift[k][i], static_cast<double>(shift_index), "target", i);
            }
            assert_int_equal(batch.special[i] != 0, leaves);
            if (leaves) {
                ++special;
                continue;
            }
            ++plain;
            same(batch.drag_work[i], work, "drag work", i);
            for (int a = 0; a < D; ++a) same(batch.fluid_force[a][i], force[a], "force on the fluid", i);
        }
    }
    if (plain < 200 || special < 100) fail_msg("too few cases: %d plain, %d special", plain, special);
}

// The long-jump landing (KickBatch::long_jumps) against displace_axis_general where round-off
// at a face decides: offsets within a few ulps of +-h/2 and jumps of whole cells, so that
// (ds + ds~)/h + 1/2 rounds across an integer and the landing moves the piece back across the
// face. Drag off, no gravity and dt = 1 make each piece's displacement its velocity exactly.
template <int D>
static void check_long_landing_at_faces(BatchCode code) {
    KickParameters<D> p;
    p.integrator = Integrator::Exponential;
    p.dt = 1;
    p.drag = drag_step(p.integrator, INFINITY, p.dt);
    p.particle_mass = 1e-6;
    const double spacings[] = {0.1, 0.01, 0.03, 0.07, 1.0 / 3.0, 0.013};
    for (int a = 0; a < D; ++a) p.cells[a] = 1000;
    std::mt19937_64 random(5 + D);
    int fixed = 0;  // pieces whose landing needed the face's correction
    for (int round = 0; round < 60; ++round) {
        for (int a = 0; a < D; ++a) p.spacing[a] = spacings[(round + a) % 6];
        KickBatch<D> batch;
        batch.long_jumps = true;
        batch.size = KickBatch<D>::kSize;
        batch.quasi = 2;
        for (int i = 0; i < batch.size; ++i) {
            batch.count[i] = 1;
            for (int a = 0; a < D; ++a) {
                const double h = p.spacing[a];
                const double side = random() % 2 ? 0.5 * h : -0.5 * h;
                batch.offset[a][i] = side * (1.0 - static_cast<double>(random() % 41) * 0x1p-53);
                batch.lump_velocity[a][i] = batch.fluid[a][i] = 0;
                batch.coordinate[a][i] = 500;
            }
            for (int k = 0; k < batch.quasi; ++k) {
                batch.fraction[k][i] = 0.5;
                for (int a = 0; a < D; ++a) {
                    const double cells = static_cast<double>(static_cast<int>(random() % 13) - 6);
                    const double tiny[] = {0.0, 1e-18, -1e-18, 0x1p-60};
                    const double s = cells * p.spacing[a] * (1.0 + static_cast<double>(static_cast<int>(random() % 9) - 4) * 0x1p-53) +
                                     tiny[random() % 4];
                    batch.velocity[k][a][i] = s == 0 ? 0.0 : s;  // (no -0: c + 0 would be +0)
                }
            }
        }
        batch.kick_and_land(p, code);
        for (int i = 0; i < batch.size; ++i) {
            assert_true(batch.special[i] == 0);
            for (int k = 0; k < batch.quasi; ++k) {
                double shift_index = 0, stride = 1;
                for (int a = 0; a < D; ++a) {
                    const double h = p.spacing[a], ds = batch.offset[a][i], s = batch.velocity[k][a][i];
                    const AxisLanding landed = displace_axis_general(ds, s, h);
                    const double moved = ds + (s - nearest_integer(s / h) * h);
                    const double across = moved - nearest_integer(moved / h) * h;
                    fixed += across >= 0.5 * h || across < -0.5 * h;
                    if (std::memcmp(&batch.landed_offset[k][a][i], &landed.offset, sizeof(double)) != 0)
                        fail_msg("ds %.17g, s %.17g, h %.17g: offset %.17g (batch) vs %.17g", ds, s, h,
                                 batch.landed_offset[k][a][i], landed.offset);
                    shift_index += landed.shift * stride;
                    stride *= static_cast<double>(p.cells[a]);
                }
                assert_true(batch.target_shift[k][i] == shift_index);
            }
        }
    }
    if (fixed < 20) fail_msg("only %d landings needed the face's correction", fixed);
}

static void test_long_landing_at_faces(void**) {
    for (BatchCode code : {BatchCode::best, BatchCode::avx2, BatchCode::baseline}) {
        check_long_landing_at_faces<2>(code);
        check_long_landing_at_faces<3>(code);
    }
}

// Bit for bit: a run of pieces into a block of sums (model/piece_sums.hpp, add_lanes) against
// PieceSums::add_piece cell by cell, in both compilations of its loop: runs that start at any
// lane, into lanes that hold sums and lanes that are empty (the first piece sets the reference),
// with pieces of very different sizes; the lanes outside the run keep their bits.
template <int D>
static void check_lanes_against_one_cell(BatchCode code) {
    std::mt19937_64 random(41 + D);
    std::uniform_real_distribution<double> unit(-1.0, 1.0);
    constexpr int kLanes = SumsBlock<D>::kLanes;
    int compared = 0, first_pieces = 0;
    for (int trial = 0; trial < 40; ++trial) {
        std::vector<PieceSums<D>> expected(kLanes);
        for (int lane = 0; lane < kLanes; ++lane) {  // some lanes hold sums already
            if ((lane + trial) % 3 == 0) continue;
            for (int p = 0; p <= lane % 3; ++p) {
                Vec<D> v, ds;
                for (int a = 0; a < D; ++a) {
                    v[a] = unit(random) * 3.0;
                    ds[a] = unit(random) * 0.05;
                }
                expected[static_cast<std::size_t>(lane)].add(std::ldexp(1.0 + unit(random), p - 3), v, ds);
            }
        }
        SumsBlock<D> block{};
        for (int lane = 0; lane < kLanes; ++lane) block.set(lane, expected[static_cast<std::size_t>(lane)]);
        const int first = trial % 37, count = 1 + (trial * 7) % (kLanes - first);
        constexpr long kStride = kLanes + 3;  // the entries of one axis, apart from the next axis's
        std::vector<double> particles(static_cast<std::size_t>(count)), velocity(D * kStride), offset(D * kStride);
        for (int i = 0; i < count; ++i) {
            particles[static_cast<std::size_t>(i)] = std::ldexp(1.0 + 0.5 * unit(random), (i % 9) - 4);
            Vec<D> v, ds;
            for (int a = 0; a < D; ++a) {
                v[a] = velocity[static_cast<std::size_t>(a * kStride + i)] = unit(random) * (i % 4 == 0 ? 1e-3 : 2.0);
                ds[a] = offset[static_cast<std::size_t>(a * kStride + i)] = unit(random) * 0.05;
            }
            PieceSums<D>& sums = expected[static_cast<std::size_t>(first + i)];
            first_pieces += sums.count == 0;
            sums.add_piece(particles[static_cast<std::size_t>(i)], v, ds);
        }
        add_lanes(block, first, count, PieceLanes{particles.data(), velocity.data(), offset.data(), kStride}, code);
        for (int lane = 0; lane < kLanes; ++lane) {
            const PieceSums<D> got = block.get(lane), want = expected[static_cast<std::size_t>(lane)];
            double x = 0, y = 0;
            if (const char* what = first_differing_entry(got, want, x, y))
                fail_msg("trial %d, lane %d, %s: %.17g (lanes) vs %.17g", trial, lane, what, x, y);
            ++compared;
        }
    }
    print_message("%d-D, %s code: %d lanes the same bits, %d first pieces\n", D,
                  batch_build_name(code), compared, first_pieces);
    assert_true(first_pieces > 50);
}

static void test_lane_sums_keep_the_bits(void**) {
    for (BatchCode code : {BatchCode::best, BatchCode::avx2, BatchCode::baseline}) {
        check_lanes_against_one_cell<2>(code);
        check_lanes_against_one_cell<3>(code);
    }
}

static void test_kick_batch_keeps_the_bits(void**) {
    for (BatchCode code : {BatchCode::best, BatchCode::avx2, BatchCode::baseline})
        for (Integrator integrator : {Integrator::Euler, Integrator::Verlet, Integrator::Exponential})
            for (int options = 0; options < 5; ++options) {  // drag off, then the bases and work displacements
                const bool drag = options > 0, quasi_basis = options == 2 || options == 4, part = options >= 3;
                for (bool long_jumps : {false, true}) {
                    check_kick_batch<2>(code, integrator, drag, quasi_basis, part, long_jumps);
                    check_kick_batch<3>(code, integrator, drag, quasi_basis, part, long_jumps);
                }
            }
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_displacement_matches_nearest_centre),
        cmocka_unit_test(test_fast_paths_keep_the_bits),
        cmocka_unit_test(test_wall_reflects_with_restitution),
        cmocka_unit_test(test_walk_agrees_with_axis_rule),
        cmocka_unit_test(test_solid_cell_reflects),
        cmocka_unit_test(test_identical_pieces_exact),
        cmocka_unit_test(test_empty_and_zero_pieces),
        cmocka_unit_test(test_zero_mean_velocity_exact),
        cmocka_unit_test(test_vanishing_direction),
        cmocka_unit_test(test_paper_dispersion_keeps_energy),
        cmocka_unit_test(test_conservative_dispersion_moments),
        cmocka_unit_test(test_symmetric_sigma_points),
        cmocka_unit_test(test_cube_root_is_cbrt),
        cmocka_unit_test(test_symmetric_eigen_2d),
        cmocka_unit_test(test_symmetric_eigen_3d),
        cmocka_unit_test(test_relaxation_factors),
        cmocka_unit_test(test_cell_arrays_staggered),
        cmocka_unit_test(test_freed_mappings_kept_zeroed),
        cmocka_unit_test(test_scratch_mappings_kept_as_they_are),
        cmocka_unit_test(test_batch_recombination_keeps_the_bits),
        cmocka_unit_test(test_lane_sums_keep_the_bits),
        cmocka_unit_test(test_kick_batch_keeps_the_bits),
        cmocka_unit_test(test_long_landing_at_faces),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
