// The cube root by the operations of the GNU C library's cbrt (sysdeps/ieee754/dbl-64/s_cbrt.c:
// x = xm 2^xe with xm in [0.5, 1), a degree-6 polynomial in xm, one rational correction step, a
// factor 2^((xe mod 3)/3) and the scaling by 2^(xe/3)), written inline: the same IEEE operations
// in the same order, so the same bits as std::cbrt where the C library is glibc's, without its
// three calls (cbrt, frexp, ldexp) a term. The radial function [3.5] takes one per cell and step;
// the calls were 13 % of the kinetic-collision step's instructions (callgrind, 128², set 7).
// tests/unit_core.cpp compares it with std::cbrt bit for bit under glibc.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>

namespace lpm {

constexpr double kCubeRootOf2 = 1.2599210498948731648, kCubeRootOf4 = 1.5874010519681994748;

// The root of xm in [0.5, 1) times `factor` (2^((xe mod 3)/3) or its inverse): glibc's degree-6
// polynomial, then its rational correction step. Inline, so that a vectorised loop can take it
// (model/collision_batch.cpp's radial function).
inline __attribute__((always_inline)) double cube_root_of_mantissa(double xm, double factor) {
    const double u = 0.354895765043919860 +
                     (1.50819193781584896 +
                      (-2.11499494167371287 +
                       (2.44693122563534430 +
                        (-1.83469277483613086 + (0.784932344976639262 - 0.145263899385486377 * xm) * xm) * xm) *
                           xm) *
                          xm) *
                         xm;
    const double t2 = u * u * u;
    return u * (t2 + 2.0 * xm) / (2.0 * t2 + xm) * factor;
}

inline double cube_root(double x) {
    std::uint64_t bits;
    std::memcpy(&bits, &x, sizeof bits);
    const std::uint64_t magnitude = bits & ~(std::uint64_t{1} << 63);
    int biased = static_cast<int>(magnitude >> 52);
    if (biased == 0x7ff || magnitude == 0) return x + x;  // inf, NaN, +-0: themselves
    std::uint64_t scaled = magnitude;
    int exponent_shift = 0;
    if (biased == 0) {  // subnormal: scaled by 2^54 (exact) to a normal number
        const double normal = std::fabs(x) * 0x1p54;
        std::memcpy(&scaled, &normal, sizeof scaled);
        biased = static_cast<int>(scaled >> 52);
        exponent_shift = 54;
    }
    // frexp: |x| = xm 2^xe, xm in [0.5, 1)
    const int xe = biased - 1022 - exponent_shift;
    const std::uint64_t mantissa_bits = (scaled & ((std::uint64_t{1} << 52) - 1)) | (std::uint64_t{1022} << 52);
    double xm;
    std::memcpy(&xm, &mantissa_bits, sizeof xm);
    constexpr double kFactor[5] = {1.0 / kCubeRootOf4, 1.0 / kCubeRootOf2, 1.0, kCubeRootOf2, kCubeRootOf4};
    const double ym = cube_root_of_mantissa(xm, kFactor[2 + xe % 3]);
    // ldexp(ym, xe / 3): a power of two between 2^-358 and 2^342 (a cube root is never subnormal),
    // so one exact multiplication
    const std::uint64_t power_bits = static_cast<std::uint64_t>(1023 + xe / 3) << 52;
    double power;
    std::memcpy(&power, &power_bits, sizeof power);
    const double root = ym * power;
    return x < 0 ? -root : root;
}

}  // namespace lpm
