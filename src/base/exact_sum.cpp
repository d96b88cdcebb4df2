// ExactSum::add_terms (base/exact_sum.hpp): the digits of many terms at once. The first loop
// has no branches and vectorises (AVX2 has the variable shifts of 64-bit lanes it needs); the
// second adds each term's three digits, which cannot be vectorised (two terms may share a digit).
#include "base/exact_sum.hpp"

#include <cstring>

namespace lpm {
namespace {

// What add_nonzero computes for each term, without its branches: a term's digits and the index
// of its lowest digit; 0 (no digits) for a zero.
struct Digits {
    std::int64_t low[64], middle[64], high[64], first[64];
};
enum class Terms { zero, finite, special };  // all zero; finite, some not zero; an inf or a NaN

LPM_HOT_INLINE Terms extract(const std::uint64_t* bits, int n, Digits& d) {
    std::uint64_t nonzero = 0;  // (a step adds many zeros: no drag work, no collisions)
    LPM_SIMD_OR(nonzero)
    for (int i = 0; i < n; ++i) nonzero |= bits[i] << 1;  // (the sign bit left out: -0)
    if (nonzero == 0) return Terms::zero;
    std::uint64_t special = 0;
    LPM_SIMD_OR(special)
    for (int i = 0; i < n; ++i) {
        const std::uint64_t b = bits[i];
        const std::uint64_t biased = (b >> 52) & 0x7ff;
        special |= biased == 0x7ff ? 1 : 0;
        // |x| = mantissa 2^(lsb - 1074): a normal number has its hidden bit and lsb = biased - 1; a
        // subnormal one is mantissa 2^-1074 (lsb = 0)
        const std::uint64_t normal = biased != 0 ? 1 : 0;
        const std::uint64_t mantissa = (b & ((std::uint64_t{1} << 52) - 1)) | normal << 52;
        const std::uint64_t lsb = biased - normal;
        const std::uint64_t shift = lsb & 31, mask = 0xffffffffu;
        // the mantissa shifted by lsb % 32 spans three digits (53 + 31 bits)
        const std::uint64_t low = (mantissa & mask) << shift;                    // < 2^63
        const std::uint64_t middle = (low >> 32) + ((mantissa >> 32) << shift);  // < 2^54
        // with x's sign: (p ^ s) - s is p for s = 0 and -p for s = -1 (all ones)
        const std::uint64_t sign = b >> 63 != 0 ? ~std::uint64_t{0} : 0;
        d.low[i] = static_cast<std::int64_t>(((low & mask) ^ sign) - sign);
        d.middle[i] = static_cast<std::int64_t>(((middle & mask) ^ sign) - sign);
        d.high[i] = static_cast<std::int64_t>(((middle >> 32) ^ sign) - sign);
        d.first[i] = static_cast<std::int64_t>(lsb >> 5);
    }
    return special != 0 ? Terms::special : Terms::finite;
}

LPM_TARGET_AVX512 Terms extract_avx512(const std::uint64_t* bits, int n, Digits& d) { return extract(bits, n, d); }
LPM_TARGET_AVX2 Terms extract_avx2(const std::uint64_t* bits, int n, Digits& d) { return extract(bits, n, d); }
Terms extract_baseline(const std::uint64_t* bits, int n, Digits& d) { return extract(bits, n, d); }

}  // namespace

void ExactSum::add_terms(const double* x, int n, BatchCode code) {
    const BatchBuild build = batch_build(code);
    for (int begin = 0; begin < n; begin += kChunk) add_chunk(x + begin, n - begin < kChunk ? n - begin : kChunk, build);
}

void ExactSum::add_chunk(const double* x, int n, BatchBuild build) {
    std::uint64_t bits[kChunk];
    std::memcpy(bits, x, sizeof(double) * static_cast<std::size_t>(n));
    Digits d;
    const Terms terms = build == BatchBuild::avx512 ? extract_avx512(bits, n, d)
                        : build == BatchBuild::avx2 ? extract_avx2(bits, n, d)
                                                    : extract_baseline(bits, n, d);
    if (terms == Terms::zero) return;
    if (terms == Terms::special) {  // an inf or a NaN among them: counted apart, by add()
        for (int i = 0; i < n; ++i) add(x[i]);
        return;
    }
    for (int i = 0; i < n; ++i) {
        std::int64_t* digit = &word_[d.first[i]];
        digit[0] += d.low[i];
        digit[1] += d.middle[i];
        digit[2] += d.high[i];
    }
    // each term moved a word by < 2^32; n < 64 past the limit still leaves room in 63 bits
    pending_ += n;
    if (pending_ >= kPendingLimit) normalise();
}

}  // namespace lpm
