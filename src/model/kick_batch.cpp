// Stages 2 and 3 for a batch of source cells (model/kick_batch.hpp, KickBatch): the loops the
// compiler vectorises. Compiled, like model/recombination.cpp, with -fno-math-errno
// -fno-trapping-math (CMakeLists.txt): a selection between two computed values is then a vector
// blend; no value changes.
#include "model/kick_batch.hpp"

#include "model/displacement.hpp"

#include <cmath>

namespace lpm {

namespace {
// the drag laws of kick (model/forces.hpp), as the batch loop's template argument
constexpr int kNoDrag = 0, kEuler = 1, kVerlet = 2, kExponential = 3;

// The longest displacement the long-jump landing takes, in cells: its quotients stay far below
// 2^52, where floor_below_2_52 (base/batch_loops.hpp) is exact_floor's value (a longer one is
// left to the one-cell code). Its arguments, q + 1/2, are never -0.
constexpr double kLongestJumpCells = 1073741824.0;  // 2^30
}  // namespace

template <int D>
void KickBatch<D>::kick_and_land(const KickParameters<D>& parameters, const Sources& in, BatchCode code) {
    const BatchBuild build = batch_build(code);
    int law = kExponential;
    if (!std::isfinite(parameters.drag.tau)) law = kNoDrag;
    else if (parameters.integrator == Integrator::Euler) law = kEuler;
    else if (parameters.integrator == Integrator::Verlet) law = kVerlet;
    // drag.work_displacement = drag as a template argument too: a selection per piece between s
    // and s - c dt, with the others, stops the vectoriser
    const bool part = parameters.work_of_drag_part;
    switch (law) {
        case kNoDrag: return run<kNoDrag, false>(parameters, in, build);
        case kEuler: return part ? run<kEuler, true>(parameters, in, build) : run<kEuler, false>(parameters, in, build);
        case kVerlet: return part ? run<kVerlet, true>(parameters, in, build) : run<kVerlet, false>(parameters, in, build);
        default: return part ? run<kExponential, true>(parameters, in, build) : run<kExponential, false>(parameters, in, build);
    }
}

template <int D>
template <int Law, bool DragPart>
void KickBatch<D>::run(const KickParameters<D>& parameters, const Sources& in, BatchBuild build) {
    if (long_jumps) return run_build<Law, DragPart, true>(parameters, in, build);
    run_build<Law, DragPart, false>(parameters, in, build);
}

template <int D>
template <int Law, bool DragPart, bool Long>
void KickBatch<D>::run_build(const KickParameters<D>& parameters, const Sources& in, BatchBuild build) {
    switch (build) {
        case BatchBuild::avx512: return cells_avx512<Law, DragPart, Long>(parameters, in);
        case BatchBuild::avx2: return cells_avx2<Law, DragPart, Long>(parameters, in);
        default: return cells_baseline<Law, DragPart, Long>(parameters, in);
    }
}

template <int D>
template <int Law, bool DragPart, bool Long>
LPM_TARGET_AVX512 void KickBatch<D>::cells_avx512(const KickParameters<D>& parameters, const Sources& in) {
    cells<Law, DragPart, Long>(parameters, in);
}

template <int D>
template <int Law, bool DragPart, bool Long>
LPM_TARGET_AVX2 void KickBatch<D>::cells_avx2(const KickParameters<D>& parameters, const Sources& in) {
    cells<Law, DragPart, Long>(parameters, in);
}

template <int D>
template <int Law, bool DragPart, bool Long>
void KickBatch<D>::cells_baseline(const KickParameters<D>& parameters, const Sources& in) {
    cells<Law, DragPart, Long>(parameters, in);
}

// Every value is computed first and then selected, as in model/recombination.cpp: an operation
// in one arm of a ?: would not be done speculatively, which stops the vectoriser.
template <int D>
template <int Law, bool DragPart, bool Long>
LPM_HOT_INLINE void KickBatch<D>::cells(const KickParameters<D>& p, const Sources& in) {
    const double dt = p.dt, tau = p.drag.tau, mass = p.particle_mass;
    const double decay = p.drag.factors.decay, lag_length = tau * p.drag.factors.lag;  // exponential
    const double trapezoid = p.drag.trapezoid;                                        // verlet
    const double half_dt_dt = 0.5 * dt * dt;                                          // no drag
    const bool quasi_basis = p.quasi_basis;
    // locals, per axis: a load through a pointer in one arm of a ?: is a branch
    double acceleration[D], spacing[D], near[D], beyond[D], within[D], cells_along[D], stride[D];
    double half[D], below_half[D], longest[D];  // the long-jump landing's
    double along = 1;
    for (int a = 0; a < D; ++a) {
        acceleration[a] = p.acceleration[a];
        spacing[a] = p.spacing[a];
        near[a] = kNearCentre * p.spacing[a];  // displace_axis's margins (model/displacement.hpp)
        beyond[a] = kPastFace * p.spacing[a];
        within[a] = kWithinNext * p.spacing[a];
        half[a] = 0.5 * p.spacing[a];
        below_half[a] = just_below_positive(half[a]);  // (h/2 > 0)
        longest[a] = kLongestJumpCells * p.spacing[a];
        cells_along[a] = static_cast<double>(p.cells[a]);
        stride[a] = along;  // Lattice::index's, exact in a double for any lattice we allocate
        along *= static_cast<double>(p.cells[a]);
    }
    for (int i = 0; i < size; ++i) {
        drag_work[i] = 0;
        for (int a = 0; a < D; ++a) fluid_force[a][i] = 0;
        special[i] = 0;
    }
    for (int k = 0; k < quasi; ++k) {  // the quasi-particles in order: each cell's sums as the one-cell code's
        // what drives the force: c itself (drag.basis = quasi) or the lump's V (chosen here: a
        // selection per piece, with the other selections, stops the vectoriser)
        const double* drives[D];
        // the inputs' pointers as locals: the stores below cannot change them
        const double* const counts = in.count;
        const double* const fractions = in.fraction[k];
        const double *velocities[D], *fluids[D], *offsets[D];
        for (int a = 0; a < D; ++a) {
            drives[a] = quasi_basis ? in.velocity[k][a] : in.lump_velocity[a];
            velocities[a] = in.velocity[k][a];
            fluids[a] = in.fluid[a];
            offsets[a] = in.offset[a];
        }
        double lowest = INFINITY, highest = -INFINITY;  // the target shifts of the slot's pieces
        double gap = 0;                                  // 1 where a lane has no piece
        LPM_SIMD_MIN_MAX(lowest, highest, gap)
        for (int i = 0; i < size; ++i) {
            const double n = counts[i] * fractions[i];
            particles[k][i] = n;
            double c[D], u[D], change[D], s[D], impulse[D], terms[D];
            double misfit = 0;  // > 0 where the piece leaves the batch's case
            double shift_index = 0;
            LPM_UNROLL
            for (int a = 0; a < D; ++a) {
                c[a] = velocities[a][i];
                u[a] = fluids[a][i];
                const double drive = drives[a][i];
                // [2.1-2.9] kick: the one of model/forces.hpp for this law
                if constexpr (Law == kNoDrag) {
                    change[a] = acceleration[a] * dt;
                    s[a] = c[a] * dt + half_dt_dt * acceleration[a];
                    impulse[a] = 0;
                } else {
                    if constexpr (Law == kEuler) {
                        change[a] = dt * (-(drive - u[a]) / tau + acceleration[a]);  // [2.8]
                        s[a] = (c[a] + 0.5 * change[a]) * dt;                        // [2.9]
                    } else if constexpr (Law == kVerlet) {
                        change[a] = dt * ((u[a] - drive) / tau + acceleration[a]) / trapezoid;
                        s[a] = (c[a] + 0.5 * change[a]) * dt;
                    } else {
                        const double terminal_gap = u[a] + tau * acceleration[a] - drive;
                        change[a] = terminal_gap * decay;
                        s[a] = c[a] * dt + terminal_gap * lag_length;
                    }
                    impulse[a] = change[a] - acceleration[a] * dt;
                }
                // [4.3]'s displacement: s, or its force-driven part s - c dt (A6)
                const double worked = DragPart ? s[a] - c[a] * dt : s[a];
                terms[a] = (c[a] - u[a]) * worked;
                // CellStep::push's test (|s| below half a cell is below its 2^52 cells, so only
                // that of the velocity), then [2.10] where the target lies inside the lattice
                const double change_finite = change[a] - change[a];  // 0, or NaN
                double shift, landed;
                bool short_enough;
                if constexpr (!Long) {
                    // displace_axis's common case: the end point within a cell of the source's centre
                    const double position = offsets[a][i] + s[a];
                    const double distance = std::fabs(position);
                    const bool centre = distance < near[a];
                    // into the next cell up or down (position >= h/2 + margin and < h - margin, or
                    // the same below 0): the test on |position|, then its sign
                    const bool moved = (distance >= beyond[a]) & (distance < within[a]);
                    shift = moved ? std::copysign(1.0, position) : 0.0;  // -1, +0 or 1
                    // position - h, position + h or position itself (x - (-h) is x + h, x - 0 is x, -0 included)
                    landed = position - shift * spacing[a];
                    // (& and |, not && and ||: a branch stops the vectoriser)
                    short_enough = (std::fabs(s[a]) < near[a]) & (centre | moved);
                } else {
                    // displace_axis_general, the formula for a jump of any length, to the same bits
                    const double whole = floor_below_2_52(s[a] / spacing[a] + 0.5);  // [s/h] = nearest_integer
                    const double moved = offsets[a][i] + (s[a] - whole * spacing[a]);  // ds + ds~
                    const double carry = floor_below_2_52(moved / spacing[a] + 0.5);
                    const double across = moved - carry * spacing[a];
                    const bool over = across >= half[a], under = across < -half[a];  // round-off at a face
                    const double inside = over ? across - spacing[a] : (under ? across + spacing[a] : across);
                    shift = (whole + carry) + (over ? 1.0 : (under ? -1.0 : 0.0));
                    const double capped = inside < half[a] ? inside : below_half[a];
                    landed = capped >= -half[a] ? capped : -half[a];
                    short_enough = std::fabs(s[a]) < longest[a];
                }
                const double target = coordinate[a][i] + shift;
                const bool fits = (change_finite == 0) & short_enough & (target >= 0) & (target < cells_along[a]);
                misfit += fits ? 0.0 : 1.0;
                landed_offset[k][a][i] = landed;
                landed_velocity[k][a][i] = c[a] + change[a];
                shift_index += shift * stride[a];
            }
            target_shift[k][i] = shift_index;
            // the cell's marks and sums over its pieces: only a piece with particles counts
            const bool used = n > 0;
            const double missing = used ? 0.0 : 1.0;
            gap = missing > gap ? missing : gap;
            special[i] = (used & (misfit != 0)) ? 1.0 : special[i];
            const double low = used ? shift_index : INFINITY, high = used ? shift_index : -INFINITY;
            lowest = low < lowest ? low : lowest;
            highest = high > highest ? high : highest;
            if constexpr (Law != kNoDrag) {  // drag on (CellStep::batched: drag off has no finite tau)
                // [4.3] W = -(m_p N / tau_p) (c - u) . s, and the force on the fluid
                const double work = -(mass * n / tau) * eigen_order_sum<D>(terms);
                drag_work[i] += used ? work : 0.0;
                LPM_UNROLL
                for (int a = 0; a < D; ++a) {
                    const double force = mass * n * impulse[a] / dt;
                    fluid_force[a][i] -= used ? force : 0.0;
                }
            }
        }
        lowest_shift[k] = lowest;
        highest_shift[k] = highest;
        gaps[k] = gap;
    }
}

template struct KickBatch<2>;
template struct KickBatch<3>;

}  // namespace lpm
