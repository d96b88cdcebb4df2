// Boundaries [MODEL §6]: the out-of-line part of one axis's landing (periodic wrap, walls, open
// sides), reached only by pieces whose target lies beyond the lattice's ends.
#include "model/boundaries.hpp"

namespace lpm {

AxisResult land_axis_outside(long j, double ds, double s, double v, long n, double h,
                             const std::array<Side, 2>& side, double restitution, double target,
                             double offset) {
    AxisResult result;
    result.velocity = v;
    result.offset = offset;
    const double cells = static_cast<double>(n);
    if (side[0] == Side::Periodic) {  // both sides periodic (checked at creation)
        target = std::fmod(target, cells);
        if (target < 0) target += cells;
        result.index = static_cast<long>(target);
        if (result.index >= n) result.index = n - 1;  // fmod round-off guard
        return result;
    }
    // Follow the path in lattice coordinates Q in [0, L): Q(t) = Q0 + rate t, t in [0, 1].
    const double length = cells * h;
    double q = (static_cast<double>(j) + 0.5) * h + ds;
    double rate = s;
    double t = 0;
    if (side[0] == Side::Wall && side[1] == Side::Wall && restitution == 1.0) {
        // elastic box: fold the end point into [0, 2L), one velocity reversal per wall hit
        double folded = std::fmod(q + s, 2.0 * length);
        if (folded < 0) folded += 2.0 * length;
        const bool odd = folded >= length;
        q = odd ? 2.0 * length - folded : folded;
        if (odd) result.velocity = -v;
        if (q >= length) q = below(length);
    } else {
        // inelastic walls: each bounce shortens what is left of the path by the restitution; a
        // path that still bounces after kMaxBounces (restitution within 1e-3 of 1 and a jump of
        // thousands of lattice lengths) stops where that bounce leaves it
        for (int bounce = 0;; ++bounce) {
            const double end = q + rate * (1.0 - t);
            if (end >= 0 && end < length) {
                q = end;
                break;
            }
            const int face = end >= length ? 1 : 0;
            const double face_position = face ? length : 0.0;
            const double hit = t + (face_position - q) / rate;
            if (side[face] == Side::Open) {
                result.inside = false;
                result.exit_end = face;
                result.exit_fraction = hit;
                return result;
            }
            q = face_position;
            t = hit;
            reflect(rate, result.velocity, restitution);
            if (rate == 0 || bounce == kMaxBounces) {  // restitution 0: stops at the wall
                if (q >= length) q = below(length);
                break;
            }
        }
    }
    double index = std::floor(q / h);
    if (index > cells - 1) index = cells - 1;
    if (index < 0) index = 0;
    result.index = static_cast<long>(index);
    result.offset = q - (index + 0.5) * h;
    if (result.offset >= 0.5 * h) result.offset = below(0.5 * h);
    if (result.offset < -0.5 * h) result.offset = -0.5 * h;
    return result;
}

}  // namespace lpm
