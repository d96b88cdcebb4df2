// Displacement algorithm [2.10]: the cell a piece lands in and its new centroid offset, for a
// displacement of any length, on one axis [MODEL §2.2].
#pragma once

#include <cmath>

namespace lpm {

// [x] = floor(x + 1/2): the nearest integer, ties upward.
inline double nearest_integer(double x) { return std::floor(x + 0.5); }

struct AxisLanding {
    double shift;   // whole cells moved (exact integer in a double, may be huge)
    double offset;  // ds+ in [-h/2, h/2)
};

// From offset ds in the source cell and displacement s, with spacing h:
//   ds~ = s - [s/h] h;  shift = [s/h] + [(ds + ds~)/h];  ds+ = ds + ds~ - [(ds + ds~)/h] h.
inline AxisLanding displace_axis(double ds, double s, double h) {
    const double whole = nearest_integer(s / h);
    const double rest = s - whole * h;  // ds~
    const double position = ds + rest;
    const double carry = nearest_integer(position / h);
    AxisLanding landing{whole + carry, position - carry * h};
    // round-off in s/h can leave ds+ a hair outside the half-open cell: move it across
    const double half = 0.5 * h;
    if (landing.offset >= half) {
        landing.offset -= h;
        landing.shift += 1;
    } else if (landing.offset < -half) {
        landing.offset += h;
        landing.shift -= 1;
    }
    // a jump of more than ~2^52 cells has no offset left to resolve: keep it in the cell
    if (!(landing.offset < half)) landing.offset = std::nextafter(half, 0.0);
    if (!(landing.offset >= -half)) landing.offset = -half;
    return landing;
}

}  // namespace lpm
