// ExactSum::add_terms (base/exact_sum.hpp): the digits of many terms at once. The first loop
// has no branches and vectorises (AVX2 has the variable shifts of 64-bit lanes it needs). Where
// every term's digits start at the first nonzero term's position or the next (terms of like
// sizes), a second vectorised loop totals them into four words; otherwise each term's three
// digits are added one term after another (two terms may share a word). Terms of like sizes whose
// first is at the upper of two positions and another at the lower go that slower way.
#include "base/exact_sum.hpp"

#include <cstring>

namespace lpm {
namespace {

// What add_nonzero computes for each term, without its branches: a term's digits and the index
// of its lowest digit; 0 (no digits) for a zero.
struct Digits {
    std::int64_t low[64], middle[64], high[64], first[64];
    std::int64_t base;   // the first nonzero term's `first`
    bool two_positions;  // every nonzero term's `first` is base or base + 1
};
enum class Terms { zero, finite, special };  // all zero; finite, some not zero; an inf or a NaN

LPM_HOT_INLINE std::uint64_t bits_of(double x) {
    std::uint64_t b;
    std::memcpy(&b, &x, sizeof b);
    return b;
}

// |x| = mantissa 2^(lsb - 1074): a normal number (biased exponent > 0) has its hidden bit and
// lsb = biased - 1; a subnormal one is mantissa 2^-1074 (lsb = 0)
LPM_HOT_INLINE std::uint64_t lowest_bit(std::uint64_t biased) { return biased - (biased != 0 ? 1 : 0); }

LPM_HOT_INLINE Terms extract(const double* x, int n, Digits& d) {
    std::uint64_t nonzero = 0;  // (a step adds many zeros: no drag work, no collisions)
    LPM_SIMD_OR(nonzero)
    for (int i = 0; i < n; ++i) nonzero |= bits_of(x[i]) << 1;  // (the sign bit left out: -0)
    if (nonzero == 0) return Terms::zero;
    // the position of the first nonzero term's lowest digit, against which the others are told
    int j = 0;
    while ((bits_of(x[j]) << 1) == 0) ++j;
    const std::int64_t base = static_cast<std::int64_t>(lowest_bit((bits_of(x[j]) >> 52) & 0x7ff) >> 5);
    std::uint64_t special = 0, deviation = 0;
    LPM_SIMD_OR2(special, deviation)
    for (int i = 0; i < n; ++i) {
        const std::uint64_t b = bits_of(x[i]);
        const std::uint64_t biased = (b >> 52) & 0x7ff;
        special |= biased == 0x7ff ? 1 : 0;
        const std::uint64_t normal = biased != 0 ? 1 : 0;  // its hidden bit
        const std::uint64_t mantissa = (b & ((std::uint64_t{1} << 52) - 1)) | normal << 52;
        const std::uint64_t lsb = lowest_bit(biased);
        const std::uint64_t shift = lsb & 31, mask = 0xffffffffu;
        // the mantissa shifted by lsb % 32 spans three digits (53 + 31 bits)
        const std::uint64_t low = (mantissa & mask) << shift;                    // < 2^63
        const std::uint64_t middle = (low >> 32) + ((mantissa >> 32) << shift);  // < 2^54
        // with x's sign: (p ^ s) - s is p for s = 0 and -p for s = -1 (all ones)
        const std::uint64_t sign = b >> 63 != 0 ? ~std::uint64_t{0} : 0;
        d.low[i] = static_cast<std::int64_t>(((low & mask) ^ sign) - sign);
        d.middle[i] = static_cast<std::int64_t>(((middle & mask) ^ sign) - sign);
        d.high[i] = static_cast<std::int64_t>(((middle >> 32) ^ sign) - sign);
        const std::int64_t first = static_cast<std::int64_t>(lsb >> 5);
        d.first[i] = first;
        // 0 or 1 where the term's digits start at base or base + 1 (a zero has none: 0)
        deviation |= mantissa != 0 ? static_cast<std::uint64_t>(first - base) : 0;
    }
    d.base = base;
    d.two_positions = deviation <= 1;
    return special != 0 ? Terms::special : Terms::finite;
}

// The digits of terms that start at the two positions `base` and `base` + 1 (or one), as four
// word totals, in one loop (integer sums: any order gives the same words). Each term's digits
// are < 2^32 in magnitude, so 64 of them stay far inside 63 bits.
LPM_HOT_INLINE void total_two_positions(const Digits& d, int n, std::int64_t (&total)[4]) {
    std::int64_t t0 = 0, t1 = 0, t2 = 0, t3 = 0;
    LPM_SIMD_SUMS(t0, t1, t2, t3)
    for (int i = 0; i < n; ++i) {
        const bool up = d.first[i] != d.base;  // at base + 1 (a zero's digits are 0 either way)
        t0 += up ? 0 : d.low[i];
        t1 += up ? d.low[i] : d.middle[i];
        t2 += up ? d.middle[i] : d.high[i];
        t3 += up ? d.high[i] : 0;
    }
    total[0] = t0;
    total[1] = t1;
    total[2] = t2;
    total[3] = t3;
}

LPM_TARGET_AVX512 Terms extract_avx512(const double* x, int n, Digits& d) { return extract(x, n, d); }
LPM_TARGET_AVX2 Terms extract_avx2(const double* x, int n, Digits& d) { return extract(x, n, d); }
Terms extract_baseline(const double* x, int n, Digits& d) { return extract(x, n, d); }
LPM_TARGET_AVX512 void total_avx512(const Digits& d, int n, std::int64_t (&t)[4]) { total_two_positions(d, n, t); }
LPM_TARGET_AVX2 void total_avx2(const Digits& d, int n, std::int64_t (&t)[4]) { total_two_positions(d, n, t); }
void total_baseline(const Digits& d, int n, std::int64_t (&t)[4]) { total_two_positions(d, n, t); }

}  // namespace

void ExactSum::add_terms(const double* x, int n, BatchCode code) {
    const BatchBuild build = batch_build(code);
    for (int begin = 0; begin < n; begin += kChunk) add_chunk(x + begin, n - begin < kChunk ? n - begin : kChunk, build);
}

void ExactSum::add_chunk(const double* x, int n, BatchBuild build) {
    Digits d;
    const Terms terms = build == BatchBuild::avx512 ? extract_avx512(x, n, d)
                        : build == BatchBuild::avx2 ? extract_avx2(x, n, d)
                                                    : extract_baseline(x, n, d);
    if (terms == Terms::zero) return;
    if (terms == Terms::special) {  // an inf or a NaN among them: counted apart, by add()
        for (int i = 0; i < n; ++i) add(x[i]);
        return;
    }
    if (d.two_positions) {  // (terms of like sizes, the common case) four word totals
        std::int64_t total[4];
        if (build == BatchBuild::avx512) total_avx512(d, n, total);
        else if (build == BatchBuild::avx2) total_avx2(d, n, total);
        else total_baseline(d, n, total);
        std::int64_t* digit = &word_[d.base];
        for (int w = 0; w < 4; ++w) digit[w] += total[w];  // (base + 3 <= 66: a digit's word, not a count's)
    } else {
        for (int i = 0; i < n; ++i) {
            std::int64_t* digit = &word_[d.first[i]];
            digit[0] += d.low[i];
            digit[1] += d.middle[i];
            digit[2] += d.high[i];
        }
    }
    // each term moved a word by < 2^32; n < 64 past the limit still leaves room in 63 bits
    pending_ += n;
    if (pending_ >= kPendingLimit) normalise();
}

}  // namespace lpm
