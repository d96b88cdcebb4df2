// Unit tests of the exact, order-independent sum (base/exact_sum.hpp) behind the step's totals
// and the scalars of a distributed lattice: exact where plain summation loses everything, the
// nearest double (ties to even) when read, the same bits for any order and grouping, and the
// words of partial sums adding up to the whole (what an integer MPI_SUM does).
#include "base/exact_sum.hpp"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include <csetjmp>
#include <cstdarg>
#include <cstddef>
#include <cstdint>
extern "C" {
#include <cmocka.h>
}

using lpm::ExactSum;

static std::uint64_t bits_of(double x) {
    std::uint64_t b;
    std::memcpy(&b, &x, sizeof b);
    return b;
}

static double sum_of(const std::vector<double>& terms) {
    ExactSum sum;
    for (double t : terms) sum.add(t);
    return sum.value();
}

static void test_exact_where_plain_summation_cancels(void**) {
    assert_true(sum_of({1e100, 1.0, -1e100}) == 1.0);  // plain left-to-right: 0
    assert_true(sum_of({1.0, 1e-30, -1.0}) == 1e-30);
    assert_true(sum_of({}) == 0.0);
    assert_true(sum_of({-2.5}) == -2.5);
    assert_true(sum_of({DBL_MAX, -DBL_MAX, DBL_MIN}) == DBL_MIN);
    const double tiny = std::ldexp(1.0, -1074);  // the smallest subnormal
    assert_true(sum_of(std::vector<double>(10, tiny)) == 10 * tiny);
    assert_true(sum_of({tiny, -tiny}) == 0.0);
    assert_true(sum_of({DBL_MAX, DBL_MAX}) == INFINITY);  // beyond the doubles: rounds to inf
}

static void test_rounds_to_nearest_ties_to_even(void**) {
    const double two53 = 9007199254740992.0;  // 2^53: spacing 2 above it
    assert_true(sum_of({two53, 1.0}) == two53);               // a tie: to even
    assert_true(sum_of({two53, 1.0, 1e-10}) == two53 + 2);    // just above the tie: up
    assert_true(sum_of({two53 + 2, 1.0}) == two53 + 4);       // a tie, odd below: up to even
    assert_true(sum_of({two53, 1.0, -1e-10}) == two53);       // just below the tie: down
    assert_true(sum_of({-two53, -1.0, -1e-10}) == -(two53 + 2));
}

static void test_same_bits_in_any_order_and_grouping(void**) {
    std::mt19937_64 random(7);
    std::uniform_real_distribution<double> mantissa(-1.0, 1.0);
    std::uniform_int_distribution<int> exponent(-60, 60);
    std::vector<double> terms(5000);
    for (double& t : terms) t = std::ldexp(mantissa(random), exponent(random));
    const double reference = sum_of(terms);
    long double plain = 0;
    for (double t : terms) plain += t;
    assert_true(std::fabs(static_cast<double>(plain) - reference) <= 1e-12 * std::fabs(reference) + 1e-300);
    for (int trial = 0; trial < 5; ++trial) {
        std::shuffle(terms.begin(), terms.end(), random);
        assert_true(bits_of(sum_of(terms)) == bits_of(reference));
        // four partial sums, merged, and their words added as an integer MPI_SUM would
        ExactSum parts[4], merged;
        for (std::size_t i = 0; i < terms.size(); ++i) parts[(i * 7 + trial) % 4].add(terms[i]);
        std::int64_t words[ExactSum::kWords] = {};
        for (const ExactSum& part : parts) {
            merged.add(part);
            const auto w = part.words();
            for (int k = 0; k < ExactSum::kWords; ++k) words[k] += w[k];
        }
        assert_true(bits_of(merged.value()) == bits_of(reference));
        assert_true(bits_of(ExactSum::from_words(words).value()) == bits_of(reference));
    }
}

static void test_infinities_and_nan(void**) {
    assert_true(sum_of({1.0, INFINITY}) == INFINITY);
    assert_true(sum_of({-INFINITY, 3.0}) == -INFINITY);
    assert_true(std::isnan(sum_of({INFINITY, -INFINITY})));
    assert_true(std::isnan(sum_of({1.0, NAN})));
}

// add_terms (the digits of many terms extracted at once, in every compilation of its loop) gives
// the words of add() one by one: over random magnitudes of both signs, zeros, subnormals, the
// largest doubles, runs of zeros, chunks with an inf or a NaN among them, and terms of like sizes
// (whose digits are totalled at two positions); and a sum of 2^26
// terms (its words far above 2^32 until the carries are made when read) reads the exact value.
// The positions of the lowest digits of nonzero terms (ExactSum's words of 32 bits), first to last.
static int digit_span(const std::vector<double>& terms) {
    int lowest = 1 << 20, highest = -1;
    for (double t : terms) {
        if (t == 0) continue;
        int e = 0;
        std::frexp(t, &e);
        const int lsb = std::max(e - 53 + 1074, 0);  // the exponent of the mantissa's last bit, from 2^-1074
        lowest = std::min(lowest, lsb >> 5);
        highest = std::max(highest, lsb >> 5);
    }
    return highest - lowest;
}

static void test_terms_at_once_as_one_by_one(void**) {
    int like_sizes = 0;  // trials whose terms' digits lie at two positions or one
    std::mt19937_64 random(17);
    std::uniform_real_distribution<double> unit(-1.0, 1.0);
    std::uniform_int_distribution<int> exponent(-1074, 1023);
    for (lpm::BatchCode code : {lpm::BatchCode::best, lpm::BatchCode::avx2, lpm::BatchCode::baseline}) {
        for (int trial = 0; trial < 400; ++trial) {
            const int n = 1 + trial % 150;  // across the chunks of 64
            std::vector<double> terms(static_cast<std::size_t>(n));
            for (double& t : terms) {
                const int kind = static_cast<int>(random() % 8);
                t = kind == 0   ? 0.0
                    : kind == 1 ? std::ldexp(unit(random), exponent(random))  // any scale, subnormals too
                    : kind == 2 ? (unit(random) < 0 ? -1 : 1) * DBL_MAX
                    : kind == 3 ? std::ldexp(unit(random), -1074 + static_cast<int>(random() % 60))
                                : unit(random) * 1e3;
            }
            if (trial % 4 == 1) {  // terms of like sizes (with zeros, -0 among them): a chunk's digits at two positions
                const int base = -1000 + static_cast<int>(random() % 2000);
                for (double& t : terms) {
                    const int kind = static_cast<int>(random() % 8);
                    t = kind == 0 ? (random() % 2 ? 0.0 : -0.0) : std::ldexp(unit(random), base + static_cast<int>(random() % 24));
                }
                like_sizes += digit_span(terms) <= 1;
            }
            if (trial % 50 == 7) std::fill(terms.begin(), terms.end(), 0.0);
            if (trial % 37 == 5) terms[static_cast<std::size_t>(n / 2)] = trial % 2 ? INFINITY : NAN;
            if (trial % 41 == 3) terms[0] = -INFINITY;
            ExactSum one_by_one, at_once;
            for (double t : terms) one_by_one.add(t);
            at_once.add_terms(terms.data(), n, code);
            const auto a = one_by_one.words(), b = at_once.words();
            if (a != b) fail_msg("%s code, trial %d: the words differ", lpm::batch_build_name(code), trial);
            const double va = one_by_one.value(), vb = at_once.value();
            assert_true(std::memcmp(&va, &vb, sizeof va) == 0);
        }
    }
    // chunks at the edges of the two-position totals: subnormals (positions 0 and 1), terms near
    // 2^1022 (position 63, whose digits reach the last digit words), a chunk that opens with -0
    // and zeros, and one whose first term sits above another (the term-by-term way)
    const std::vector<std::vector<double>> edges = {
        {std::ldexp(1.0, -1074), -std::ldexp(3.0, -1060), std::ldexp(5.0, -1045), std::ldexp(1.0, -1040)},
        {std::ldexp(1.5, 1022), -std::ldexp(1.25, 1021), std::ldexp(1.0, 1000), DBL_MAX},
        {-0.0, 0.0, -0.0, 3.5, -2.25, 0.0, 1e-3},
        {std::ldexp(1.0, 40), std::ldexp(1.0, 10), 7.0, -std::ldexp(1.0, 33)},
    };
    for (lpm::BatchCode code : {lpm::BatchCode::best, lpm::BatchCode::avx2, lpm::BatchCode::baseline})
        for (const std::vector<double>& chunk : edges) {
            ExactSum one_by_one, at_once;
            for (double t : chunk) one_by_one.add(t);
            at_once.add_terms(chunk.data(), static_cast<int>(chunk.size()), code);
            assert_true(one_by_one.words() == at_once.words());
        }
    print_message("%d trials of terms at two digit positions or one\n", like_sizes);
    assert_true(like_sizes > 100);
    // 2^20 chunks of 64 equal terms: 2^26 terms, each 1 + 2^-52 (every digit of the mantissa)
    ExactSum many;
    std::vector<double> chunk(64, 1.0 + DBL_EPSILON);
    for (int k = 0; k < (1 << 20); ++k) many.add_terms(chunk.data(), 64);
    assert_true(many.value() == std::ldexp(1.0 + DBL_EPSILON, 26));
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_exact_where_plain_summation_cancels),
        cmocka_unit_test(test_rounds_to_nearest_ties_to_even),
        cmocka_unit_test(test_same_bits_in_any_order_and_grouping),
        cmocka_unit_test(test_infinities_and_nan),
        cmocka_unit_test(test_terms_at_once_as_one_by_one),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
