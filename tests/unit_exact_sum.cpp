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

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_exact_where_plain_summation_cancels),
        cmocka_unit_test(test_rounds_to_nearest_ties_to_even),
        cmocka_unit_test(test_same_bits_in_any_order_and_grouping),
        cmocka_unit_test(test_infinities_and_nan),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
