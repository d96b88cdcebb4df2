// An exact, order-independent sum of doubles: every double is a multiple of 2^-1074 below
// 2^1024, so the sum is kept as one fixed-point integer (32-bit digits in 64-bit words, so
// that carries can wait) and rounded to the nearest double only when read. Any grouping or
// order of the same terms (threads, blocks, MPI ranks) gives the same integer, hence the same
// bits: the reproducible summation the step's totals need on a distributed lattice. The digits
// of two sums add digit by digit, so a distributed sum is an integer MPI_SUM of the words.
#pragma once

#include "base/batch_loops.hpp"
#include "base/vec.hpp"

#include <array>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>

namespace lpm {

class ExactSum {
public:
    // 32-bit digits from 2^-1074 up to 2^1102: the largest double and 2^78 more for carries
    static constexpr int kDigits = 68;
    // the words a sum travels as: the digits, then the counts of +inf, -inf and NaN terms
    static constexpr int kWords = kDigits + 3;

    // inline, so that the many zeros a step adds (no drag work, nothing out) cost a compare
    LPM_HOT_INLINE void add(double x) {
        if (x != 0) add_nonzero(x);
    }
    void add_nonzero(double x) {
        // the fields of the double itself (frexp and ldexp were three library calls a term)
        std::uint64_t bits;
        std::memcpy(&bits, &x, sizeof bits);
        const int biased = static_cast<int>((bits >> 52) & 0x7ff);
        std::uint64_t mantissa = bits & ((std::uint64_t{1} << 52) - 1);
        if (biased == 0x7ff) {  // inf or NaN: counted apart
            word_[mantissa != 0 ? kDigits + 2 : (x > 0 ? kDigits : kDigits + 1)] += 1;
            return;
        }
        // |x| = mantissa 2^(lsb - 1074): a normal number has its hidden bit and lsb = biased - 1; a
        // subnormal one is mantissa 2^-1074 (lsb = 0)
        int lsb = 0;
        if (biased != 0) {
            mantissa |= std::uint64_t{1} << 52;
            lsb = biased - 1;
        }
        // the mantissa shifted by lsb % 32 spans three digits (53 + 31 bits)
        const int shift = lsb % 32;
        const std::uint64_t mask = 0xffffffffu;
        const std::uint64_t parts[3] = {(mantissa << shift) & mask,
                                        (shift == 0 ? mantissa >> 32 : mantissa >> (32 - shift)) & mask,
                                        shift == 0 ? 0 : mantissa >> (64 - shift)};
        const int digit = lsb / 32;
        const std::int64_t sign = x < 0 ? -1 : 1;
        for (int d = 0; d < 3; ++d) word_[digit + d] += sign * static_cast<std::int64_t>(parts[d]);
        if (++pending_ >= kPendingLimit) normalise();
    }

    // The terms x[0, n) (any n), as add() one by one would (the same integer: the sum has no
    // order). Their digits are extracted in a loop the compiler vectorises and then, for terms of
    // like sizes, totalled in another, else added one term after another (base/exact_sum.cpp).
    void add_terms(const double* x, int n, BatchCode code = BatchCode::best);

    void add(const ExactSum& other) {
        ExactSum copy = other;
        copy.normalise();
        normalise();
        for (int w = 0; w < kWords; ++w) word_[w] += copy.word_[w];
        pending_ = 1;
    }

    // The words, digits carried (each in [0, 2^32) but the top one, which is signed), for a sum
    // across processes: summing the words of several sums is the sum of their values.
    std::array<std::int64_t, kWords> words() const {
        ExactSum copy = *this;
        copy.normalise();
        return copy.word_;
    }
    // Words summed over at most 2^30 carried sums.
    static ExactSum from_words(const std::int64_t* words) {
        ExactSum sum;
        for (int w = 0; w < kWords; ++w) sum.word_[w] = words[w];
        sum.pending_ = 1;
        sum.normalise();
        return sum;
    }

    // The sum rounded to the nearest double (ties to even); inf or NaN where the terms were.
    double value() const {
        const std::int64_t positive_inf = word_[kDigits], negative_inf = word_[kDigits + 1];
        if (word_[kDigits + 2] > 0 || (positive_inf > 0 && negative_inf > 0)) return NAN;
        if (positive_inf > 0) return INFINITY;
        if (negative_inf > 0) return -INFINITY;
        ExactSum magnitude = *this;
        magnitude.normalise();
        const bool negative = magnitude.word_[kDigits - 1] < 0;
        if (negative) {
            for (int d = 0; d < kDigits; ++d) magnitude.word_[d] = -magnitude.word_[d];
            magnitude.normalise();
        }
        const double rounded = magnitude.round_magnitude();
        return negative ? -rounded : rounded;
    }

private:
    static constexpr int kBias = 1074;
    static constexpr int kChunk = 64;  // terms whose digits are extracted at once
    void add_chunk(const double* x, int n, BatchBuild build);
    static constexpr int kPendingLimit = 1 << 30;  // each add moves a word by < 2^32

    // Carries every digit into [0, 2^32), the top one keeping the sign.
    void normalise() {
        std::int64_t carry = 0;
        for (int d = 0; d < kDigits - 1; ++d) {
            const std::int64_t v = word_[d] + carry;
            carry = v >> 32;  // arithmetic: the floor of v / 2^32
            word_[d] = v - carry * (std::int64_t{1} << 32);
        }
        word_[kDigits - 1] += carry;
        pending_ = 0;
    }

    // A normalised, non-negative sum to the nearest double.
    double round_magnitude() const {
        int top = kDigits - 1;
        while (top >= 0 && word_[top] == 0) --top;
        if (top < 0) return 0.0;
        auto digit = [&](int d) { return d >= 0 ? static_cast<std::uint64_t>(word_[d]) : std::uint64_t{0}; };
        const int bits = 32 * top + (64 - __builtin_clzll(digit(top)));  // bit length of the integer
        if (bits <= 53)  // exact: the integer has at most two digits and fits a double
            return std::ldexp(static_cast<double>(digit(1) << 32 | digit(0)), -kBias);
        // the top 64 bits of the integer, and whether any bit below them is set
        const int lead = bits - 32 * top;  // 1..32: the bits of the top digit
        const std::uint64_t high = digit(top) << (64 - lead) | digit(top - 1) << (32 - lead) | digit(top - 2) >> lead;
        bool sticky = (digit(top - 2) & ((std::uint64_t{1} << lead) - 1)) != 0;
        for (int d = top - 3; d >= 0 && !sticky; --d) sticky = word_[d] != 0;
        std::uint64_t mantissa = high >> 11;
        const std::uint64_t rest = high & 0x7ff;
        if (rest > 0x400 || (rest == 0x400 && (sticky || (mantissa & 1)))) ++mantissa;
        return std::ldexp(static_cast<double>(mantissa), bits - 53 - kBias);
    }

    std::array<std::int64_t, kWords> word_{};
    int pending_ = 0;
};

}  // namespace lpm
