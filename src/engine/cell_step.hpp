// Stages 1-3 of one step for one source cell, in MODEL §2's order: collisions rewrite the
// cell's quasi-particles, the forces move each of them, the displacement rule and the
// boundaries say where it lands. Each landed piece goes to `emit`; diffusion (stage 4,
// engine/diffusion_passes.hpp) spreads the collected sums, and stage 5 (engine/recombiner.hpp)
// runs once every piece has landed. A stage the scene leaves off is one untaken branch per cell
// or per piece.
#pragma once

#include "base/error.hpp"
#include "base/vec.hpp"
#include "engine/batch_gather.hpp"
#include "engine/box.hpp"
#include "engine/diagnostics.hpp"
#include "engine/host_fields.hpp"
#include "engine/lump_state.hpp"
#include "engine/packing_step.hpp"
#include "engine/totals.hpp"
#include "model/boundaries.hpp"
#include "model/collision_batch.hpp"
#include "model/collisions.hpp"
#include "model/dispersion.hpp"
#include "model/forces.hpp"
#include "model/kick_batch.hpp"
#include "model/lattice.hpp"
#include "model/packing.hpp"
#include "scene/config.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace lpm {

template <int D>
class CellStep {
public:
    // `lattice` is the global one; `box` the cells of it this simulation holds.
    CellStep(const Config& config, const Lattice<D>& lattice, const Box<D>& box, const Halo<D>& halo,
             const HostFields<D>& host, const Boundaries<D>& boundaries)
        : config_(config), lattice_(lattice), box_(box), host_(host), boundaries_(boundaries),
          law_(config.restitution, config.tangential_restitution, config.friction, D),
          acceleration_(acceleration_of<D>(config)), diameter_cubed_(std::pow(config.diameter, 3)), packing_(config_, lattice, box, halo, host, acceleration_),
          lands_as_slab_(config.packing || config.landing == LandingShape::Cell) {
        for (int a = 0; a < D; ++a) max_jump_[a] = kMaxJumpCells * lattice.spacing[a];
        if (!config.tau_varies())  // off or Stokes: one tau for the whole run
            constant_drag_ = drag_step(config.integrator, relaxation_time(config, 0.0, 0.0), config.dt);
        batched_ = config.batch_kicks && !lands_as_slab_ && !config.tau_varies() &&
                   !(config.collisions && config.collision_transport == CollisionTransport::Collisional) &&
                   (config.drag != Drag::Off) == std::isfinite(constant_drag_.tau);  // (the batch's test of drag)
        kick_parameters_ = kick_parameters<D>(config, lattice, constant_drag_, acceleration_);
    }

    // The lump of `cell` in `from` through stages 1-3; writes the cell's diagnostics and returns
    // what it adds to the run's totals. `step_number` only names the step in error messages.
    template <class Emit>
    CellTotals<D> advance(long cell, const LumpState<D>& from, double step_number, StepDiagnostics<D>& diagnostics,
                          Emit&& emit) const {
        CellTotals<D> totals;
        Source source = load(cell, from);
        double spread_scale = 1;  // collision.transport = collisional: < 1 where the particles collide
        if (config_.collisions) spread_scale = collide_cell(cell, from, source.quasi, diagnostics, totals);
        if (config_.packing && source.packing.packed) move_as_one(source.quasi);  // model/packing.hpp
        DragStep drag = config_.tau_varies() ? drag_step(config_.integrator, source.lump_tau, config_.dt) : constant_drag_;
        Vec<D> fluid_force = Vec<D>::Zero();
        if (spread_scale < 1) {  // every kick first: the contraction needs their mean
            std::array<Kick<D>, QuasiParticles<D>::kMax> kicks;
            for (int k = 0; k < source.quasi.size; ++k) {
                const double particles = source.count * source.quasi.fraction[k];
                if (!(particles > 0)) continue;
                kicks[k] = push(source, source.quasi.velocity[k], particles, step_number, drag, totals, fluid_force);
            }
            contract_spread<D>(source.quasi, spread_scale, kicks);  // model/displacement.hpp
            for (int k = 0; k < source.quasi.size; ++k) {
                const double particles = source.count * source.quasi.fraction[k];
                if (particles > 0) land(source, kicks[k], source.quasi.velocity[k], particles, totals, emit);
            }
        } else {  // each kick lands at once, so that it stays in registers (a copy through the stack
                  // stalls on store forwarding)
            for (int k = 0; k < source.quasi.size; ++k) {
                const double particles = source.count * source.quasi.fraction[k];
                if (!(particles > 0)) continue;
                // 2. forces [2.1-2.9], with the drag work [4.3] and the force on the fluid
                const Kick<D> kicked =
                    push(source, source.quasi.velocity[k], particles, step_number, drag, totals, fluid_force);
                land(source, kicked, source.quasi.velocity[k], particles, totals, emit);
            }
        }
        diagnostics.drag_work[cell] = totals.drag_work;
        LumpState<D>::put(diagnostics.fluid_force, cell, fluid_force);
        return totals;
    }

    // Whether advance_batch may take this step's cells: no packing, point landings, a drag
    // relaxation time that is the same for the whole run, ballistic transport, no solid cells.
    bool batched() const { return batched_ && !boundaries_.has_solid_cells(); }

    // advance() for the cells [cells, cells + size) (ascending, size <= KickBatch::kSize), with
    // the same pieces in the same order and the same bits: the collisions as a batch (kinetic form,
    // model/collision_batch.hpp) or cell by cell, the kicks and landings as one batch
    // (model/kick_batch.hpp), then each cell's pieces in order. `enter(cell)` precedes a cell's
    // pieces; a cell the batch leaves (a long jump, a side, a non-finite value) goes through
    // advance() there. Returns how many cells it left so.
    // Where the cells are consecutive, none is special and the pieces' shifts are uniform
    // (KickBatch::uniform_shifts), `collect_run(first, batch, shift, order)` may take every piece
    // at once (it says whether it did) instead of emit, in the same order.
    template <class Enter, class Emit, class CollectRun>
    int advance_batch(const long* cells, int size, const LumpState<D>& from, double step_number,
                       StepDiagnostics<D>& diagnostics, KickBatch<D>& batch, Enter&& enter, Emit&& emit,
                       CollectRun&& collect_run, StepSums<D>& sums) const {
        double collision_work[KickBatch<D>::kSize], colliding[KickBatch<D>::kSize], radial[KickBatch<D>::kSize],
            phi[KickBatch<D>::kSize];
        long global[KickBatch<D>::kSize];
        const bool collide_as_batch = collides_as_batch(config_);  // (model/collision_batch.hpp)
        enter(cells[0]);  // (a failure before the first piece is the first cell's)
        batch.quasi = from.slots;  // (at most QuasiParticles::kMax: slots_for)
        const int requested = size;
        const QuasiInputs quasi_inputs = !config_.collisions ? QuasiInputs::in_place
                                         : collide_as_batch  ? QuasiInputs::copied
                                                             : QuasiInputs::by_caller;  // collide_cell's below
        const bool run_of_cells = consecutive(cells, size);  // (engine/batch_gather.hpp, as the next two)
        const typename KickBatch<D>::Sources sources =
            gather_cells<D>(cells, size, run_of_cells, from, host_, quasi_inputs, batch);
        locate_cells<D>(cells, size, run_of_cells, box_, lattice_, batch, global);
        std::fill_n(collision_work, size, 0.0);
        for (int i = 0; collide_as_batch && i < size; ++i) phi[i] = fraction_of(batch.count[i]);
        if (collide_as_batch) radial_distribution_batch(config_.radial, phi, size, config_.max_packing, radial);  // radial_at's
        for (int i = 0; quasi_inputs == QuasiInputs::by_caller && i < size; ++i) {
            const long cell = cells[i];
            QuasiParticles<D> quasi;
            from.load_quasi(cell, quasi);
            CellTotals<D> collided;
            bool gathered = true;
            try {  // 1. (ballistic: no spread scale)
                collide_cell(cell, from, quasi, diagnostics, collided);
            } catch (...) { gathered = false; }
            if (!gathered || quasi.size > batch.quasi) {  // the batch ends before this cell: advance()
                size = i;                                 // then fails there in order (or steps it)
                break;
            }
            collision_work[i] = collided.collision_work;
            for (int k = 0; k < batch.quasi; ++k) {
                const bool held = k < quasi.size;
                batch.fraction[k][i] = held ? quasi.fraction[k] : 0.0;
                for (int a = 0; a < D; ++a) batch.velocity[k][a][i] = held ? quasi.velocity[k][a] : 0.0;
            }
        }
        batch.size = size;
        if (collide_as_batch) {  // 1. as collide_cell's kinetic form
            collide_kinetic_batch<D>(batch, radial, kinetic_collision_parameters(config_, law_, lattice_.cell_volume()),
                                     collision_work, colliding);
            for (int i = 0; i < size; ++i) {
                diagnostics.collision_work[cells[i]] = collision_work[i];
                diagnostics.collision_count[cells[i]] = colliding[i];
            }
        }
        batch.kick_and_land(kick_parameters_, sources);  // 2. and 3.
        long shift[KickBatch<D>::kMaxQuasi];
        int order[KickBatch<D>::kMaxQuasi];
        const bool run = size == requested && run_of_cells && !batch.any_special() &&
                         batch.uniform_shifts(shift, order) && collect_run(cells[0], batch, shift, order);
        int left = 0;
        const bool dragged = config_.drag != Drag::Off, worked = dragged || config_.collisions;
        for (int i = 0; (worked || !run) && i < size; ++i) {  // (a run without work: nothing per cell)
            const long cell = cells[i];
            if (!run) {
                enter(cell);
                if (batch.special[i] != 0) {
                    sums.add(advance(cell, from, step_number, diagnostics, emit));
                    ++left;
                    continue;
                }
                batch.emit_pieces(i, global[i], emit);
            }
            if (dragged) {  // (else the cell's drag work and force are 0, as the diagnostics were cleared)
                diagnostics.drag_work[cell] = batch.drag_work[i];
                for (int a = 0; a < D; ++a) diagnostics.fluid_force[a][cell] = batch.fluid_force[a][i];
            }
        }
        // the work of the cells stepped here, none of whose pieces left (a special cell's came with advance())
        if (worked) sums.add_work(batch.drag_work, collision_work, run ? nullptr : batch.special, size);
        for (int i = size; i < requested; ++i) {  // the cells from one the gathering left
            enter(cells[i]);
            sums.add(advance(cells[i], from, step_number, diagnostics, emit));
        }
        return left + requested - size;
    }

private:
    // What every quasi-particle of a source cell shares.
    struct Source {
        double count;
        long global;  // the cell's global index (error messages name it)
        std::array<long, D> coordinates;  // in the global lattice
        Vec<D> offset;
        Vec<D> lump_velocity;
        Vec<D> fluid;
        double phi;       // only for the hindered closure
        double lump_tau;  // tau_p at the lump's slip velocity (INFINITY without drag)
        QuasiParticles<D> quasi;
        SourcePacking<D> packing;  // only with packing = on (engine/packing_step.hpp)
    };

    LPM_HOT_INLINE Source load(long cell, const LumpState<D>& from) const {
        Source source;
        source.count = from.count[cell];
        source.global = box_.global_index(cell);
        source.coordinates = box_.whole ? lattice_.coordinates(cell) : box_.global_coordinates(cell);
        source.offset = from.get(from.offset, cell);
        source.lump_velocity = from.get(from.velocity, cell);
        source.fluid = from.get(host_.fluid_velocity, cell);
        source.phi = config_.drag == Drag::Hindered ? fraction_of(source.count) : 0.0;
        source.lump_tau = config_.drag != Drag::Off
                              ? relaxation_time(config_, (source.lump_velocity - source.fluid).norm(), source.phi)
                              : INFINITY;
        if (config_.packing) prepare_packing(source, from);
        from.load_quasi(cell, source.quasi);
        return source;
    }

    // packing = on: out of line, so that off costs a branch
    LPM_COLD void prepare_packing(Source& source, const LumpState<D>& from) const {
        packing_.prepare(source.packing, source.coordinates, source.count, source.fluid, source.offset, from);
    }

    double fraction_of(double count) const {
        return volume_fraction<D>(count, config_.diameter, lattice_.cell_volume(), diameter_cubed_);
    }
    double radial_at(double count) const {  // g0 at the cell's phi
        return radial_distribution(config_.radial, fraction_of(count), config_.max_packing);
    }

    // 1. collisions [MODEL §4]: rewrite the cell's quasi-particles, write its diagnostics and its
    // totals' collision work; returns the spread scale of collision.transport = collisional
    // (< 1 where the particles collide), else 1.
    double collide_cell(long cell, const LumpState<D>& from, QuasiParticles<D>& quasi, StepDiagnostics<D>& diagnostics,
                        CellTotals<D>& totals) const {
        const double count = from.count[cell];
        const double energy_before =  // the cell's kinetic energy, as the kinetic_energy field reads it
            config_.tracks_work_excess() ? 0.5 * config_.particle_mass * count * from.mean_square_speed(cell) : 0.0;
        const CollisionOutcome outcome = collide(quasi, from, cell);
        diagnostics.collision_work[cell] = outcome.work;
        diagnostics.collision_count[cell] = outcome.colliding;
        if (config_.tracks_work_excess())  // the estimate's excess over what the cell held
            diagnostics.collision_work_excess[cell] = std::max(-outcome.work - energy_before, 0.0);
        totals.collision_work = outcome.work;
        if (config_.collision_transport == CollisionTransport::Collisional && count > 0)
            // [MODEL §3] the velocity persists for 1/omega_D, omega_D = (1 + e) omega / D (Enskog
            // self-diffusion); outcome.colliding = N omega dt in the kinetic model
            return collisional_spread_scale((1.0 + config_.restitution) / D * outcome.colliding / count);
        return 1;
    }

    CollisionOutcome collide(QuasiParticles<D>& quasi, const LumpState<D>& from, long cell) const {
        const double count = from.count[cell];
        const bool paper = config_.collision_model == CollisionModel::Paper;
        const Mat<D> covariance = paper ? from.covariance_matrix(cell) : Mat<D>::Zero();  // (the paper's theta)
        CollisionCell<D> input{count, count / lattice_.cell_volume(), radial_at(count),
                               from.has_normal() ? from.get(from.impact_normal, cell) : Vec<D>::Zero(), &covariance};
        if (paper)
            return paper_collisions<D>(quasi, input, config_, law_, lattice_.cell_volume());
        return kinetic_collisions<D>(quasi, input, config_, law_);
    }

    // Stage 2 for one quasi-particle of velocity c: its kick, the drag work it does [4.3] and
    // the force it puts on the fluid, after the checks that make a bad step fail cleanly.
    LPM_HOT_INLINE Kick<D> push(const Source& source, const Vec<D>& c, double particles, double step_number,
                                DragStep& drag, CellTotals<D>& totals, Vec<D>& fluid_force) const {
        const Config& config = config_;
        const double dt = config.dt;
        const bool drag_on = config.drag != Drag::Off;
        const bool quasi_basis = config.drag_basis == DragBasis::Quasi;
        const double tau = drag_on && quasi_basis ? relaxation_time(config, (c - source.fluid).norm(), source.phi)
                                                  : source.lump_tau;
        if (config.integrator == Integrator::Euler && config.tau_varies() && dt > 2.0 * tau)
            fail(Errc::unstable, "integrator = euler is unstable here: time.dt = ", dt,
                 " s > 2 tau_p = ", 2.0 * tau, " s in cell ", source.global,
                 " (tau_p depends on the slip velocity); use integrator = exponential or a smaller step");
        if (!(tau == drag.tau)) drag = drag_step(config.integrator, tau, dt);
        Kick<D> kicked = kick<D>(config.integrator, c, quasi_basis ? c : source.lump_velocity, source.fluid,
                                 acceleration_, drag, dt);
        if (config.packing) {
            if (source.packing.contact.any) {  // the packed side stops the path (model/packing.hpp)
                Vec<D> velocity = c + kicked.velocity_change;
                stop_at_contact(source.packing.contact, source.offset, dt, kicked.displacement, velocity);
                kicked.velocity_change = velocity - c;
            } else if (config.drag == Drag::Hindered) {  // a free suspension crosses at the face's flux
                for (int a = 0; a < D; ++a) kicked.displacement[a] *= source.packing.face_scale[a][kicked.displacement[a] > 0];
            }
        }
        if (drag_on) {
            // [4.3] W = -(m_p M / tau_p) (c - u) . s, with s full or its force-driven part (A6)
            const double mass = config.particle_mass;
            const Vec<D> s = config.drag_work_displacement == DragWorkDisplacement::Drag
                                 ? Vec<D>(kicked.displacement - c * dt)
                                 : kicked.displacement;
            totals.drag_work += -(mass * particles / tau) * (c - source.fluid).dot(s);
            fluid_force -= mass * particles * kicked.drag_impulse / dt;
        }
        // one test for the common case: a displacement below 2^52 cells is finite, too
        bool usable = true;
        for (int a = 0; a < D; ++a) {
            const bool finite = std::isfinite(kicked.velocity_change[a]);  // (no call inside the &: clang warns)
            usable &= (std::fabs(kicked.displacement[a]) < max_jump_[a]) & finite;
        }
        if (!usable) refuse_kick(source, kicked, step_number);
        return kicked;
    }

    // Why a kick cannot be used (out of line: it fails the step).
    [[noreturn]] LPM_COLD void refuse_kick(const Source& source, const Kick<D>& kicked, double step_number) const {
        if (!kicked.displacement.allFinite() || !kicked.velocity_change.allFinite())
            fail(Errc::numerical, "a non-finite velocity or displacement arose in cell ", source.global, " during step ",
                 step_number, " (the step was rolled back)");
        int a = 0;  // cell counts beyond 2^52 are not representable
        while (a + 1 < D && std::fabs(kicked.displacement[a]) < max_jump_[a]) ++a;
        fail(Errc::numerical, "a displacement of ", kicked.displacement[a], " m (more than 2^52 cells) arose in cell ",
             source.global, " during step ", step_number, " (the step was rolled back)");
    }

    // 3. displacement [2.10] and boundaries [MODEL §6] of one kicked quasi-particle of velocity c
    template <class Emit>
    LPM_HOT_INLINE void land(const Source& source, const Kick<D>& kicked, const Vec<D>& c, double particles,
                             CellTotals<D>& totals, Emit& emit) const {
        if (lands_as_slab_) return land_as_slab(source, kicked, c, particles, totals, emit);
        land_piece(source, kicked.displacement, c + kicked.velocity_change, particles, totals, emit);
    }

    // packing = on or landing = cell: one flag on the hot path, the rest out of line
    template <class Emit>
    LPM_COLD void land_as_slab(const Source& source, const Kick<D>& kicked, const Vec<D>& c, double particles,
                               CellTotals<D>& totals, Emit& emit) const {
        if (config_.packing) {  // a dense lump lands as a slab (model/packing.hpp)
            const double staying = source.packing.any_fan ? land_fans(source, kicked, c, particles, totals, emit)
                                                          : particles;
            land_slab(source, source.packing.slab, kicked.displacement, c + kicked.velocity_change, staying, totals,
                      emit);
            return;
        }
        // landing = cell: area weighting (model/packing.hpp)
        land_slab(source, in_cell_slab(source.offset, lattice_.spacing), kicked.displacement,
                  c + kicked.velocity_change, particles, totals, emit);
    }

    // Stage 3 for one piece: where it lands (diffusion spreads it later, from its target's sums).
    template <class Emit>
    LPM_HOT_INLINE void land_piece(const Source& source, const Vec<D>& displacement, const Vec<D>& velocity,
                                   double particles, CellTotals<D>& totals, Emit& emit) const {
        const Landing<D> landing = boundaries_.land(source.coordinates, source.offset, displacement, velocity);
        if (!landing.inside) {
            totals.out[landing.exit_axis][landing.exit_end] += particles;
            return;
        }
        emit(landing, particles);
    }

    // A piece as a slab `width` wide (packing = on: the lump's, landing = cell: the widest in its cell);
    // where it straddles a cell face, each side's part lands as a piece at that part's centroid.
    template <class Emit>
    LPM_COLD void land_slab(const Source& source, const Vec<D>& width, const Vec<D>& displacement,
                            const Vec<D>& velocity, double particles, CellTotals<D>& totals, Emit& emit) const {
        if (!for_each_slab_part<D>(source.offset, width, displacement, lattice_.spacing,
                                   [&](const Vec<D>& part_displacement, double share) {
                                       land_piece(source, part_displacement, velocity, particles * share, totals, emit);
                                   }))
            land_piece(source, displacement, velocity, particles, totals, emit);  // in one cell: the piece
    }

    // packing = on, hindered closure: the lump's shares that leave as fans (engine/packing_step.hpp)
    // each land just across their face, with the quasi-particle's velocity; returns the particles
    // that stay with the lump.
    template <class Emit>
    LPM_COLD double land_fans(const Source& source, const Kick<D>& kicked, const Vec<D>& c, double particles,
                              CellTotals<D>& totals, Emit& emit) const {
        double left = particles;
        for_each_fan<D>(source.packing.fan, source.offset, kicked.displacement, lattice_.spacing,
                        [&](const Vec<D>& displacement, double share) {
                            land_piece(source, displacement, c + kicked.velocity_change, particles * share, totals, emit);
                            left -= particles * share;
                        });
        return std::max(left, 0.0);
    }

    const Config config_;  // a copy: read on every piece, kept next to the rest
    const Lattice<D>& lattice_;
    const Box<D>& box_;
    const HostFields<D>& host_;
    const Boundaries<D>& boundaries_;
    CollisionLaw law_;
    Vec<D> acceleration_;                      // (1 - rho_f/rho_p) g [2.1], or 0
    double diameter_cubed_;                    // d^3, for the 3-D volume fraction
    DragStep constant_drag_;                   // drag off or Stokes: what every quasi-particle's step needs
    Vec<D> max_jump_;                          // 2^52 cells per axis: the longest displacement a step takes
    PackingStep<D> packing_;                   // packing = on
    bool lands_as_slab_;                       // packing = on or landing = cell
    bool batched_;                             // advance_batch applies (but for solid cells)
    KickParameters<D> kick_parameters_;        // what advance_batch's kicks share
};

}  // namespace lpm
