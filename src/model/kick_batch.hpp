// Stages 2 and 3 [2.1-2.10] for a batch of source cells at once: every quasi-particle's kick
// under a drag relaxation time that is the same for the whole run (drag off or Stokes), the drag
// work [4.3] and the force on the fluid it gives, and where it lands when its target lies inside
// the lattice (within a cell of its source, or, with long_jumps, up to 2^30 cells away). Entry by
// entry in arrays over the batch (structure of arrays), so that the loop over its cells has no
// calls and no branches and the compiler can vectorise it. The operations are those of kick
// (model/forces.hpp), CellStep::push and displace_axis (model/displacement.hpp), in the same
// order, so the same bits (tests/unit_core.cpp compares them). A cell with a piece that needs
// anything else (a longer jump, a side of the lattice, a non-finite value) is marked `special`
// and left to the one-cell code, which says why where it fails.
#pragma once

#include "base/batch_loops.hpp"
#include "base/vec.hpp"
#include "model/boundaries.hpp"
#include "model/dispersion.hpp"
#include "model/forces.hpp"
#include "model/lattice.hpp"
#include "scene/config.hpp"

namespace lpm {

// What every piece of a batch shares: the scene's forces and the lattice.
template <int D>
struct KickParameters {
    Integrator integrator = Integrator::Exponential;
    DragStep drag;                // tau infinite: drag off (no drag work, no force on the fluid)
    bool quasi_basis = false;     // drag.basis = quasi: the force driven by c itself, not by V
    bool work_of_drag_part = false;  // drag.work_displacement = drag: W [4.3] on s - c dt (A6)
    double dt = 0;
    double particle_mass = 0;
    Vec<D> acceleration = Vec<D>::Zero();  // (1 - rho_f/rho_p) g [2.1]
    Vec<D> spacing = Vec<D>::Zero();
    std::array<long, D> cells{};  // of the global lattice, per axis
};

// The scene's: `drag` the step of its one relaxation time, `acceleration` (1 - rho_f/rho_p) g.
template <int D>
KickParameters<D> kick_parameters(const Config& config, const Lattice<D>& lattice, const DragStep& drag,
                                  const Vec<D>& acceleration) {
    KickParameters<D> p;
    p.integrator = config.integrator;
    p.drag = drag;
    p.quasi_basis = config.drag_basis == DragBasis::Quasi;
    p.work_of_drag_part = config.drag_work_displacement == DragWorkDisplacement::Drag;
    p.dt = config.dt;
    p.particle_mass = config.particle_mass;
    p.acceleration = acceleration;
    p.spacing = lattice.spacing;
    p.cells = lattice.cells;
    return p;
}

template <int D>
struct KickBatch {
    static constexpr int kSize = 32;
    static constexpr int kMaxQuasi = QuasiParticles<D>::kMax;
    int size = 0;
    int quasi = 0;  // quasi-particle slots per cell (a cell with fewer has fraction 0 in the rest)
    // the landing: displace_axis's common case (a jump of less than half a cell, the target within
    // a cell of the source's centre), or its general formula for jumps of up to 2^30 cells, which
    // costs two divisions per axis more (Schedule::advance_band chooses)
    bool long_jumps = false;
    // in, per cell: the lump's count, offset ds and velocity V, the fluid's velocity u, and the
    // cell's coordinates in the global lattice (doubles, as displace_axis's test compares them)
    double count[kSize];
    double offset[D][kSize], lump_velocity[D][kSize], fluid[D][kSize], coordinate[D][kSize];
    // in, per quasi-particle: q_k and c_k
    double fraction[kMaxQuasi][kSize], velocity[kMaxQuasi][D][kSize];
    // out, per quasi-particle: its particles N q_k (a piece only where > 0), its velocity and
    // offset where it lands, and its target's global index less the source's
    double particles[kMaxQuasi][kSize];
    double landed_velocity[kMaxQuasi][D][kSize], landed_offset[kMaxQuasi][D][kSize];
    double target_shift[kMaxQuasi][kSize];
    // out, per cell: the drag work and the force on the fluid (summed over its quasi-particles in
    // order, as the one-cell code does), and 1 where the cell is left to the one-cell code, else 0
    double drag_work[kSize], fluid_force[D][kSize];
    double special[kSize];
    // out, per quasi-particle slot: the least and the largest target shift of its pieces (+inf
    // and -inf where it has none), and 1 where a lane has no piece of it (0: a piece in every lane)
    double lowest_shift[kMaxQuasi], highest_shift[kMaxQuasi], gaps[kMaxQuasi];

    // Where the kicks read the inputs above, lanes [0, size) from each pointer: the batch's own
    // arrays (own_sources), or, for a run of consecutive cells, the state's arrays where they lie
    // (engine/batch_gather.hpp), which saves copying them.
    struct Sources {
        const double* count;
        const double *offset[D], *lump_velocity[D], *fluid[D];
        const double* fraction[kMaxQuasi];
        const double* velocity[kMaxQuasi][D];
    };
    Sources own_sources() const {
        Sources in;
        in.count = count;
        for (int a = 0; a < D; ++a) {
            in.offset[a] = offset[a];
            in.lump_velocity[a] = lump_velocity[a];
            in.fluid[a] = fluid[a];
        }
        for (int k = 0; k < kMaxQuasi; ++k) {
            in.fraction[k] = fraction[k];
            for (int a = 0; a < D; ++a) in.velocity[k][a] = velocity[k][a];
        }
        return in;
    }

    // The kicks and landings of cells [0, size), from the batch's own inputs or from `in`. Out of
    // line (model/kick_batch.cpp), compiled there with the flags its vectorised loops need.
    void kick_and_land(const KickParameters<D>& parameters, BatchCode code = BatchCode::best) {
        kick_and_land(parameters, own_sources(), code);
    }
    void kick_and_land(const KickParameters<D>& parameters, const Sources& in, BatchCode code = BatchCode::best);

    // Cell i's landed pieces, in the order of its quasi-particles, to emit(landing, particles);
    // `source` is the cell's global index.
    template <class Emit>
    LPM_HOT_INLINE void emit_pieces(int i, long source, Emit& emit) const {
        for (int k = 0; k < quasi; ++k) {
            const double n = particles[k][i];
            if (!(n > 0)) continue;
            Landing<D> landing;
            landing.cell = source + static_cast<long>(target_shift[k][i]);
            for (int a = 0; a < D; ++a) {
                landing.offset[a] = landed_offset[k][a][i];
                landing.velocity[a] = landed_velocity[k][a][i];
            }
            emit(landing, n);
        }
    }

    // Whether a cell of [0, size) is left to the one-cell code.
    bool any_special() const {
        double any = 0;
        for (int i = 0; i < size; ++i) any += special[i];
        return any != 0;
    }
    // Whether each quasi-particle slot's pieces all land at one shift from their sources
    // (shift[k]; a slot without pieces gets 0), as in a smooth flow; then `order` lists the slots
    // by shift, the largest first, equal shifts by k. Taken slot by slot in that order, the
    // pieces of consecutive sources meet each target by source, then quasi-particle: the
    // canonical order (a target's pieces from slots k and k' come from sources that differ by
    // the difference of their shifts).
    bool uniform_shifts(long* shift, int* order) const {
        for (int k = 0; k < quasi; ++k) {
            const bool none = !(lowest_shift[k] <= highest_shift[k]);
            if (!none && lowest_shift[k] != highest_shift[k]) return false;
            shift[k] = none ? 0 : static_cast<long>(lowest_shift[k]);
            int at = k;  // insertion by shift, the largest first; a stable one keeps k ascending
            for (; at > 0 && shift[order[at - 1]] < shift[k]; --at) order[at] = order[at - 1];
            order[at] = k;
        }
        return true;
    }

private:
    template <int Law, bool DragPart>
    void run(const KickParameters<D>& parameters, const Sources& in, BatchBuild build);
    template <int Law, bool DragPart, bool Long>
    void run_build(const KickParameters<D>& parameters, const Sources& in, BatchBuild build);
    template <int Law, bool DragPart, bool Long>
    void cells_avx512(const KickParameters<D>& parameters, const Sources& in);
    template <int Law, bool DragPart, bool Long>
    void cells_avx2(const KickParameters<D>& parameters, const Sources& in);
    template <int Law, bool DragPart, bool Long>
    void cells_baseline(const KickParameters<D>& parameters, const Sources& in);
    template <int Law, bool DragPart, bool Long>
    void cells(const KickParameters<D>& parameters, const Sources& in);
};

}  // namespace lpm
