#include "simulation.hpp"

#include "error.hpp"
#include "forces.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace lpm {
namespace {

int thread_index() {
#ifdef _OPENMP
    return omp_get_thread_num();
#else
    return 0;
#endif
}

// threads = 0: every core OpenMP offers; without OpenMP always one.
int resolve_threads(int requested) {
#ifdef _OPENMP
    return requested > 0 ? requested : std::max(1, omp_get_num_procs());
#else
    (void)requested;
    return 1;
#endif
}

template <int D>
bool finite(const Vec<D>& v) {
    return v.allFinite();
}

// Quasi-particle slots per cell: 3 of [2.16], plus c6, c7 of the paper's collision split; or the
// 2D+1 sigma points of the conservative dispersion.
int slots_for(const Config& config, int dim) {
    if (config.dispersion == Dispersion::Conservative) return 2 * dim + 1;
    return config.collisions && config.collision_model == CollisionModel::Paper ? 5 : 3;
}

}  // namespace

std::unique_ptr<SimulationBase> make_simulation(const Scene& scene) {
    const Config config = make_config(scene);
    if (config.dim == 2) return std::make_unique<Simulation<2>>(scene, config);
    fail(LPM_ERROR_UNSUPPORTED, "only 2-D lattices are supported in this version");
}

template <int D>
Simulation<D>::Simulation(const Scene& scene, const Config& config)
    : scene_(scene), config_(config), lattice_(config), boundaries_(lattice_, host_.solid, host_.solid_cells),
      law_(config.restitution, config.tangential_restitution, config.friction) {
    const long cells = lattice_.size();
    const int slots = slots_for(config_, D);
    track_normal_ = config.collisions && config.collision_model == CollisionModel::Paper &&
                    config.impact_normal == ImpactNormal::Paper;
    host_.resize(cells);
    now_.lumps.resize(cells, slots, track_normal_);
    now_.diagnostics.resize(cells);
    next_.resize(cells, slots, track_normal_);
    next_diagnostics_.resize(cells);
    parked_.lumps.resize(cells, slots, track_normal_);
    parked_.diagnostics.resize(cells);
    sums_.assign(cells, PieceSums<D>{});
    if (track_normal_) normal_sums_.assign(cells, NormalSums<D>{});
    reached_.assign((static_cast<std::size_t>(cells) + 63) / 64, 0);
    threads_ = resolve_threads(config.threads);
    // blocks of the canonical piece order: fixed by the lattice alone (multiples of 64 cells,
    // about 128 of them on a large lattice)
    block_ = std::min(32768L, std::max(64L, (cells / 128) & ~63L));
    block_totals_.resize(static_cast<std::size_t>((cells + block_ - 1) / block_));
    {  // the step's scratch, allocated once (the piece files grow to their need)
        const std::size_t bands = static_cast<std::size_t>(threads_);
        pieces_.resize(bands * bands);
        band_occupied_.resize(bands);
        failure_.resize(bands);
    }
    if (!config.tau_varies())  // off or Stokes: one tau for the whole run
        constant_drag_ = drag_step(config.integrator, relaxation_time(config, 0.0, 0.0), config.dt);
    for (int a = 0; a < D; ++a)  // [MODEL §5] variance 2 D_B dt per axis, in cells^2
        stencil_[a] = diffusion_stencil(2.0 * config.diffusion_coefficient * config.dt /
                                        (lattice_.spacing[a] * lattice_.spacing[a]));
}

template <int D>
double Simulation<D>::volume_fraction(double count) const {
    // 2-D area fraction phi = N pi d^2 / (4 dx dy) [MODEL §1, A8]; in 3-D N V_p / volume
    if (D == 2) return count * M_PI * config_.diameter * config_.diameter / (4.0 * lattice_.cell_volume());
    return count * M_PI * std::pow(config_.diameter, 3) / (6.0 * lattice_.cell_volume());
}

template <int D>
QuasiParticles<D> Simulation<D>::disperse(const LumpMoments<D>& lump) const {
    return config_.dispersion == Dispersion::Conservative ? conservative_dispersion(lump)
                                                          : paper_dispersion(lump);
}

template <int D>
void Simulation<D>::store(LumpState<D>& lumps, long cell, const LumpMoments<D>& lump,
                          const QuasiParticles<D>& quasi, const Vec<D>& normal) const {
    lumps.count[cell] = lump.count;
    if (lumps.has_normal()) LumpState<D>::put(lumps.impact_normal, cell, normal);
    LumpState<D>::put(lumps.offset, cell, lump.offset);
    LumpState<D>::put(lumps.mean_velocity, cell, lump.mean);
    LumpState<D>::put(lumps.velocity, cell, quasi.lump_velocity);
    for (int a = 0; a < D; ++a)
        for (int b = a; b < D; ++b) lumps.covariance[packed_index<D>(a, b)][cell] = lump.covariance(a, b);
    for (int k = 0; k < lumps.slots; ++k) {
        const bool used = k < quasi.size;
        lumps.fraction[lumps.slot(cell, k)] = used ? quasi.fraction[k] : 0.0;
        for (int a = 0; a < D; ++a)
            lumps.quasi_velocity[a][lumps.slot(cell, k)] = used ? quasi.velocity[k][a] : 0.0;
    }
}

// ---------------------------------------------------------------------------------------------
// Sources: binning discrete particles [MODEL §1]

template <int D>
void Simulation<D>::add_particles(std::size_t count, const double* const* position,
                                  const double* const* velocity, const double* weight) {
    if (count == 0) return;
    struct Placed {
        long cell;
        double weight;
        Vec<D> offset;
        Vec<D> velocity;
    };
    std::vector<Placed> placed(count);
    const char* axis_name = "xyz";
    double added = 0;
    for (std::size_t p = 0; p < count; ++p) {
        placed[p].weight = weight ? weight[p] : 1.0;
        if (!(std::isfinite(placed[p].weight) && placed[p].weight > 0))
            fail(LPM_ERROR_INVALID_VALUE, "parcel ", p, ": weight ", placed[p].weight, " must be finite and > 0");
        added += placed[p].weight;
        std::array<long, D> cell{};
        for (int a = 0; a < D; ++a) {
            const double x = position[a][p];
            const double v = velocity[a][p];
            if (!std::isfinite(x) || !std::isfinite(v))
                fail(LPM_ERROR_INVALID_VALUE, "particle ", p, ": ", axis_name[a], " = ", x, ", v",
                     axis_name[a], " = ", v, " (positions and velocities must be finite)");
            const double low = lattice_.origin[a];
            const double high = low + static_cast<double>(lattice_.cells[a]) * lattice_.spacing[a];
            if (!(x >= low && x < high))
                fail(LPM_ERROR_OUTSIDE_LATTICE, "particle ", p, " at ", axis_name[a], " = ", x,
                     " is outside the lattice [", low, ", ", high, ")");
            double index = std::floor((x - low) / lattice_.spacing[a]);
            index = std::min(std::max(index, 0.0), static_cast<double>(lattice_.cells[a] - 1));
            cell[a] = static_cast<long>(index);
            double offset = x - lattice_.centre(a, cell[a]);
            const double half = 0.5 * lattice_.spacing[a];
            if (offset >= half) offset = below(half);  // rounding on the wrong side of a face
            if (offset < -half) offset = -half;
            placed[p].offset[a] = offset;
            placed[p].velocity[a] = v;
        }
        placed[p].cell = lattice_.index(cell);
        if (host_.solid[placed[p].cell])
            fail(LPM_ERROR_OUTSIDE_LATTICE, "particle ", p, " is in solid cell ", placed[p].cell);
    }
    // group by cell, keeping input order within a cell
    std::vector<std::size_t> order(count);
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t a, std::size_t b) { return placed[a].cell < placed[b].cell; });

    struct Result {
        long cell;
        LumpMoments<D> lump;
        QuasiParticles<D> quasi;
        Vec<D> normal;
    };
    std::vector<Result> results;
    const Vec<D> half = 0.5 * lattice_.spacing;
    const LumpState<D>& lumps = now_.lumps;
    for (std::size_t first = 0; first < count;) {
        const long cell = placed[order[first]].cell;
        PieceSums<D> sums;
        NormalSums<D> normal;
        // what the cell holds comes first: its quasi-particles, at its offset
        const Vec<D> held_offset = lumps.get(lumps.offset, cell);
        for (int k = 0; k < lumps.slots; ++k) {
            const double particles = lumps.count[cell] * lumps.fraction[lumps.slot(cell, k)];
            sums.add(particles, lumps.quasi(cell, k), held_offset);
            if (track_normal_) normal.add(particles, held_offset);
        }
        std::size_t last = first;
        for (; last < count && placed[order[last]].cell == cell; ++last) {
            const Placed& piece = placed[order[last]];
            sums.add(piece.weight, piece.velocity, piece.offset);
            if (track_normal_) normal.add(piece.weight, piece.offset);
        }
        const LumpMoments<D> lump = finish(sums, half);
        if (!std::isfinite(lump.rms_speed) || !lump.covariance.allFinite() || !std::isfinite(lump.count))
            fail(LPM_ERROR_NUMERICAL, "binning the particles of cell ", cell,
                 " overflows (velocities too large to square)");
        results.push_back({cell, lump, disperse(lump), track_normal_ ? normal.normal(sums) : Vec<D>::Zero()});
        first = last;
    }
    // the occupied cells after the addition (allocated before anything changes)
    std::vector<long> occupied;
    occupied.reserve(now_.lumps.occupied.size() + results.size());
    auto held = now_.lumps.occupied.begin();
    for (const Result& result : results) {  // both ascending: a merge
        for (; held != now_.lumps.occupied.end() && *held < result.cell; ++held) occupied.push_back(*held);
        if (held != now_.lumps.occupied.end() && *held == result.cell) ++held;
        occupied.push_back(result.cell);
    }
    occupied.insert(occupied.end(), held, now_.lumps.occupied.end());
    // nothing can fail from here on
    for (const Result& result : results) store(now_.lumps, result.cell, result.lump, result.quasi, result.normal);
    now_.lumps.occupied.swap(occupied);
    now_.totals.particles_added += added;
}

// ---------------------------------------------------------------------------------------------
// Host fields

template <int D>
void Simulation<D>::set_field(const std::string& name, const double* values) {
    const long cells = lattice_.size();
    for (long c = 0; c < cells; ++c)
        if (!std::isfinite(values[c]))
            fail(LPM_ERROR_INVALID_VALUE, "field '", name, "': value ", values[c], " at cell ", c,
                 " is not finite");
    if (name == "solid") {
        long solid_cells = 0;
        for (long c = 0; c < cells; ++c) {
            if (values[c] != 0 && values[c] != 1)
                fail(LPM_ERROR_INVALID_VALUE, "field 'solid' takes 0 or 1, got ", values[c], " at cell ", c);
            if (values[c] == 1 && now_.lumps.count[c] > 0)
                fail(LPM_ERROR_INVALID_VALUE, "cell ", c, " holds ", now_.lumps.count[c],
                     " particles and cannot be made solid");
            solid_cells += values[c] == 1;
        }
        for (long c = 0; c < cells; ++c) host_.solid[c] = values[c] == 1 ? 1 : 0;
        host_.solid_cells = solid_cells;
        return;
    }
    const char* velocity_names[] = {"fluid_velocity_x", "fluid_velocity_y", "fluid_velocity_z"};
    for (int a = 0; a < D; ++a) {
        if (name == velocity_names[a]) {
            std::copy(values, values + cells, host_.fluid_velocity[a].begin());
            return;
        }
    }
    fail(LPM_ERROR_UNKNOWN_NAME, "unknown host field '", name,
         "' (settable: solid, fluid_velocity_x, fluid_velocity_y)");
}

// ---------------------------------------------------------------------------------------------
// The step

template <int D>
void Simulation<D>::step(int steps) {
    if (steps < 0) fail(LPM_ERROR_INVALID_VALUE, "lpm_sim_step: nsteps must be >= 0, got ", steps);
    if (steps == 0) return;
    if (steps == 1) {
        step_once();  // transactional by itself: writes scratch, swaps at the end
        return;
    }
    // Rollback without copying: the state at the start of the call is parked in a third buffer
    // that the remaining steps never write (they alternate between the other two).
    const Totals totals_before = now_.totals;
    step_once();  // transactional by itself; now the start state sits in next_
    std::swap(next_, parked_.lumps);
    std::swap(next_diagnostics_, parked_.diagnostics);
    try {
        for (int s = 1; s < steps; ++s) step_once();
    } catch (...) {
        std::swap(now_.lumps, parked_.lumps);
        std::swap(now_.diagnostics, parked_.diagnostics);
        now_.totals = totals_before;
        throw;
    }
}

template <int D>
template <class Emit>
CellTotals<D> Simulation<D>::advance_cell(long cell, StepDiagnostics<D>& diagnostics, Emit&& emit) const {
    const Config& config = config_;
    const LumpState<D>& from = now_.lumps;
    const double dt = config.dt;
    const double mass = config.particle_mass;
    const bool drag_on = config.drag != Drag::Off;
    const bool quasi_basis = config.drag_basis == DragBasis::Quasi;
    const bool check_stability = config.integrator == Integrator::Euler && config.tau_varies();
    const bool force_displacement_only = config.drag_work_displacement == DragWorkDisplacement::Drag;
    Vec<D> acceleration;
    for (int a = 0; a < D; ++a) acceleration[a] = config.acceleration[a];

    CellTotals<D> totals;
    const double count = from.count[cell];
    const std::array<long, D> source = lattice_.coordinates(cell);
    const Vec<D> offset = from.get(from.offset, cell);
    const Vec<D> lump_velocity = from.get(from.velocity, cell);
    const Vec<D> fluid = from.get(host_.fluid_velocity, cell);
    const double phi = config.drag == Drag::Hindered ? volume_fraction(count) : 0.0;
    const double lump_tau = drag_on ? relaxation_time(config, (lump_velocity - fluid).norm(), phi) : INFINITY;
    Vec<D> fluid_force = Vec<D>::Zero();
    QuasiParticles<D> quasi;
    quasi.size = from.slots;
    for (int k = 0; k < from.slots; ++k) {
        quasi.fraction[k] = from.fraction[from.slot(cell, k)];
        quasi.velocity[k] = from.quasi(cell, k);
    }
    // 1. collisions [MODEL §4]: rewrite the cell's quasi-particles
    if (config.collisions) {
        const CollisionOutcome outcome = collide(quasi, cell);
        diagnostics.collision_work[cell] = outcome.work;
        diagnostics.collision_count[cell] = outcome.colliding;
        totals.collision_work = outcome.work;
    }
    const double step_number = now_.totals.steps + 1;
    DragStep drag = config.tau_varies() ? drag_step(config.integrator, lump_tau, dt) : constant_drag_;
    for (int k = 0; k < quasi.size; ++k) {
        const double particles = count * quasi.fraction[k];
        if (!(particles > 0)) continue;
        const Vec<D> c = quasi.velocity[k];
        // 2. forces [2.8, 2.9]
        const double tau = drag_on && quasi_basis ? relaxation_time(config, (c - fluid).norm(), phi) : lump_tau;
        if (check_stability && dt > 2.0 * tau)
            fail(LPM_ERROR_UNSTABLE, "integrator = euler is unstable here: time.dt = ", dt,
                 " s > 2 tau_p = ", 2.0 * tau, " s in cell ", cell,
                 " (tau_p depends on the slip velocity); use integrator = exponential or a smaller step");
        if (!(tau == drag.tau)) drag = drag_step(config.integrator, tau, dt);
        const Kick<D> kicked = kick<D>(config.integrator, c, quasi_basis ? c : lump_velocity, fluid, acceleration, drag, dt);
        if (drag_on) {
            // [4.3] W = -(m_p M / tau_p) (c - u) . s, with s full or its force-driven part (A6)
            const Vec<D> s = force_displacement_only ? Vec<D>(kicked.displacement - c * dt) : kicked.displacement;
            totals.drag_work += -(mass * particles / tau) * (c - fluid).dot(s);
            fluid_force -= mass * particles * kicked.drag_impulse / dt;
        }
        if (!kicked.displacement.allFinite() || !kicked.velocity_change.allFinite())
            fail(LPM_ERROR_NUMERICAL, "a non-finite velocity or displacement arose in cell ", cell,
                 " during step ", step_number, " (the step was rolled back)");
        for (int a = 0; a < D; ++a)  // cell counts beyond 2^52 are not representable
            if (!(std::fabs(kicked.displacement[a]) < kMaxJumpCells * lattice_.spacing[a]))
                fail(LPM_ERROR_NUMERICAL, "a displacement of ", kicked.displacement[a],
                     " m (more than 2^52 cells) arose in cell ", cell, " during step ", step_number,
                     " (the step was rolled back)");
        // 3. displacement and boundaries [2.10], [MODEL §6]
        const Landing<D> landing = boundaries_.land(source, offset, kicked.displacement, c + kicked.velocity_change);
        if (!landing.inside) {
            totals.out[landing.exit_axis][landing.exit_end] += particles;
            continue;
        }
        if (!config.diffusion) {
            emit(landing, particles);
            continue;
        }
        // 4. diffusion [MODEL §5]: the landed piece spread over whole-cell shifts, each shift moved
        // like any displacement (walls, open sides, solid cells)
        const std::array<long, D> landed = lattice_.coordinates(landing.cell);
        std::array<int, D> shift;
        for (int a = 0; a < D; ++a) shift[a] = -stencil_[a].reach;
        for (;;) {
            double weight = 1;
            bool unshifted = true;
            for (int a = 0; a < D; ++a) {
                weight *= stencil_[a].at(shift[a]);
                unshifted = unshifted && shift[a] == 0;
            }
            if (weight > 0) {
                const Landing<D> spread = unshifted ? landing : boundaries_.shift(landed, landing, shift);
                if (spread.inside) emit(spread, particles * weight);
                else totals.out[spread.exit_axis][spread.exit_end] += particles * weight;
            }
            int a = 0;  // next shift, x fastest
            while (a < D && ++shift[a] > stencil_[a].reach) {
                shift[a] = -stencil_[a].reach;
                ++a;
            }
            if (a == D) break;
        }
    }
    diagnostics.drag_work[cell] = totals.drag_work;
    LumpState<D>::put(diagnostics.fluid_force, cell, fluid_force);
    return totals;
}

// Cell totals enter the run's totals in cell order, whatever the thread count.
template <int D>
static void accumulate(Totals& totals, const CellTotals<D>& cell) {
    totals.drag_work += cell.drag_work;
    totals.collision_work += cell.collision_work;
    for (int a = 0; a < D; ++a)
        for (int e = 0; e < 2; ++e) totals.particles_out[a][e] += cell.out[a][e];
}

template <int D>
void Simulation<D>::recombine_cell(long cell, const PieceSums<D>& sums, const NormalSums<D>* normal) {
    const LumpMoments<D> lump = finish(sums, Vec<D>(0.5 * lattice_.spacing));
    if (!std::isfinite(lump.count) || !std::isfinite(lump.rms_speed) || !finite(lump.mean) ||
        !lump.covariance.allFinite() || !finite(lump.offset))
        fail(LPM_ERROR_NUMERICAL, "a non-finite value arose in cell ", cell, " during step ",
             now_.totals.steps + 1, " (the step was rolled back)");
    store(next_, cell, lump, disperse(lump), normal ? normal->normal(sums) : Vec<D>::Zero());
}

// A piece for `cell` enters its sums (in canonical order) and marks the cell as reached.
template <int D>
inline void Simulation<D>::collect(long cell, double particles, const Vec<D>& velocity, const Vec<D>& offset) {
    sums_[cell].add(particles, velocity, offset);
    if (track_normal_) normal_sums_[cell].add(particles, offset);
    reached_[static_cast<std::size_t>(cell) >> 6] |= std::uint64_t{1} << (cell & 63);
}

// 5. recombination [2.11-2.18] of the cells [begin, end) (begin a multiple of 64): the cells of
// the next state that held a lump and that no piece reaches are emptied; each reached cell is
// recombined, its sums reset, and it joins `occupied` (ascending). `stale` lists the cells of
// the next state that hold a lump from two steps ago, ascending, within [begin, end).
template <int D>
void Simulation<D>::recombine_range(long begin, long end, const long* stale, const long* stale_end,
                                    std::vector<long>& occupied) {
    auto is_reached = [&](long cell) {
        return (reached_[static_cast<std::size_t>(cell) >> 6] >> (cell & 63)) & 1;
    };
    for (; stale != stale_end; ++stale)
        if (!is_reached(*stale)) next_.clear_cell(*stale);
    occupied.clear();
    const std::size_t first_word = static_cast<std::size_t>(begin) >> 6;
    const std::size_t last_word = (static_cast<std::size_t>(end) + 63) >> 6;
    for (std::size_t w = first_word; w < last_word; ++w) {
        for (std::uint64_t bits = reached_[w]; bits != 0; bits &= bits - 1) {
            const long cell = static_cast<long>(w * 64 + static_cast<std::size_t>(__builtin_ctzll(bits)));
            recombine_cell(cell, sums_[cell], track_normal_ ? &normal_sums_[cell] : nullptr);
            sums_[cell] = PieceSums<D>{};
            if (track_normal_) normal_sums_[cell] = NormalSums<D>{};
            occupied.push_back(cell);
        }
        reached_[w] = 0;
    }
}

// After a failed step: the scratch (sums, marks, next state) back to all zero. Rare, so a full pass.
template <int D>
void Simulation<D>::reset_scratch() {
    std::fill(sums_.begin(), sums_.end(), PieceSums<D>{});
    if (track_normal_) std::fill(normal_sums_.begin(), normal_sums_.end(), NormalSums<D>{});
    std::fill(reached_.begin(), reached_.end(), std::uint64_t{0});
    next_.clear_all();
    next_diagnostics_.resize(lattice_.size());
}

template <int D>
void Simulation<D>::step_once() {
    Totals totals = now_.totals;
    try {
        step_blocks(totals);
    } catch (...) {
        reset_scratch();
        throw;
    }
    if (!std::isfinite(totals.drag_work) || !std::isfinite(totals.collision_work)) {
        reset_scratch();
        fail(LPM_ERROR_NUMERICAL, "the drag or collision work became non-finite during step ", totals.steps + 1);
    }
    totals.steps += 1;
    totals.time = totals.steps * config_.dt;
    // commit
    std::swap(now_.lumps, next_);
    std::swap(now_.diagnostics, next_diagnostics_);
    now_.totals = totals;
}

template <int D>
static void add_totals(CellTotals<D>& sum, const CellTotals<D>& cell) {
    sum.drag_work += cell.drag_work;
    sum.collision_work += cell.collision_work;
    for (int a = 0; a < D; ++a)
        for (int e = 0; e < 2; ++e) sum.out[a][e] += cell.out[a][e];
}

// The step, on any number of threads, with the same bits.
//
// The canonical order in which a target cell receives its pieces is fixed by the lattice alone:
// the lattice is cut into blocks of block_ consecutive cells; first come the pieces from sources
// in the target's own block, by source cell (then quasi-particle, then diffusion shift), then the
// pieces from other blocks, by source cell. A band of threads is a run of whole blocks (the
// blocks are multiples of 64 cells, so no two threads share a word of the reached-cell marks):
// thread t advances the occupied cells of band t in cell order; a piece that stays in its block
// goes straight into the sums, which only thread t touches; a piece that leaves its block is
// filed under the band of its target. After a barrier, thread u adds the pieces filed for band u,
// those of band 0's sources first, then band 1's, ... (source order), and recombines its band.
// Totals are summed per block, then block by block. The first failure in cell order is reported.
template <int D>
void Simulation<D>::step_blocks(Totals& totals) {
    const long cells = lattice_.size();
    const int threads = threads_;
    const std::size_t bands = static_cast<std::size_t>(threads);
    const long blocks = (cells + block_ - 1) / block_;
    StepDiagnostics<D>& diagnostics = next_diagnostics_;
    const LumpState<D>& from = now_.lumps;
    auto band_begin = [&](long band) { return std::min(cells, (blocks * band / threads) * block_); };
    // the band of a cell: the t with band_begin(t) <= cell < band_begin(t + 1)
    auto band_of = [&](long cell) {
        const long block = cell / block_;
        long band = (block * threads) / blocks;
        while (band + 1 < threads && band_begin(band + 1) <= cell) ++band;
        while (band > 0 && band_begin(band) > cell) --band;
        return static_cast<std::size_t>(band);
    };
    // where each band starts in an ascending cell list
    auto slice = [&](const std::vector<long>& list, long band) {
        return std::lower_bound(list.begin(), list.end(), band_begin(band)) - list.begin();
    };
    std::fill(block_totals_.begin(), block_totals_.end(), CellTotals<D>{});
    for (auto& f : failure_) f.value.reset();

    auto advance_band = [&](int t) {
        const std::size_t mine = static_cast<std::size_t>(t);
        for (std::size_t u = 0; u < bands; ++u) pieces_[mine * bands + u].value.clear();
        try {
            // the diagnostics of the step before last, then this step's sources, of band t
            const std::vector<long>& written = diagnostics.written;
            diagnostics.clear(written.begin() + slice(written, t), written.begin() + slice(written, t + 1));
            long block_first = -1, block_end = -1;
            CellTotals<D> block_sum;  // of the current block, stored when the block ends
            auto emit = [&](const Landing<D>& landing, double particles) {
                if (landing.cell >= block_first && landing.cell < block_end)
                    collect(landing.cell, particles, landing.velocity, landing.offset);
                else
                    pieces_[mine * bands + band_of(landing.cell)].value.push_back(
                        {landing.cell, particles, landing.velocity, landing.offset});
            };
            const long* first = from.occupied.data() + slice(from.occupied, t);
            const long* last = from.occupied.data() + slice(from.occupied, t + 1);
            for (const long* cell = first; cell != last; ++cell) {
                if (*cell >= block_end) {
                    if (block_first >= 0) block_totals_[static_cast<std::size_t>(block_first / block_)] = block_sum;
                    block_first = *cell / block_ * block_;
                    block_end = block_first + block_;
                    block_sum = CellTotals<D>{};
                }
                add_totals(block_sum, advance_cell(*cell, diagnostics, emit));
            }
            if (block_first >= 0) block_totals_[static_cast<std::size_t>(block_first / block_)] = block_sum;
        } catch (const Error& error) {
            failure_[mine].value = std::make_unique<Error>(error);
        } catch (...) {
            failure_[mine].value = std::make_unique<Error>(LPM_ERROR_INTERNAL, "a thread of the step failed");
        }
    };
    // 5. recombination [2.11-2.18] of band t, the filed pieces added in source order
    auto recombine_band = [&](int t) {
        const std::size_t mine = static_cast<std::size_t>(t);
        try {
            for (std::size_t source = 0; source < bands; ++source)
                for (const Piece<D>& piece : pieces_[source * bands + mine].value)
                    collect(piece.cell, piece.particles, piece.velocity, piece.offset);
            const long* stale = next_.occupied.data();
            recombine_range(band_begin(t), band_begin(t + 1), stale + slice(next_.occupied, t),
                            stale + slice(next_.occupied, t + 1), band_occupied_[mine].value);
        } catch (const Error& error) {
            failure_[mine].value = std::make_unique<Error>(error);
        } catch (...) {
            failure_[mine].value = std::make_unique<Error>(LPM_ERROR_INTERNAL, "a thread of the step failed");
        }
    };
    auto failed = [&] {
        for (const auto& f : failure_)
            if (f.value) return true;
        return false;
    };
    if (threads == 1) {
        advance_band(0);
        if (!failed()) recombine_band(0);
    } else {
        bool any_failure = false;
        #pragma omp parallel num_threads(threads)
        {
            const int t = thread_index();
            advance_band(t);
            #pragma omp barrier
            #pragma omp single
            {
                any_failure = failed();
            }  // (implicit barrier)
            if (!any_failure) recombine_band(t);
        }
    }
    for (auto& f : failure_)
        if (f.value) throw *f.value;  // bands are in cell order: the first is the lowest cell
    diagnostics.written.assign(from.occupied.begin(), from.occupied.end());
    if (threads == 1) {
        next_.occupied.swap(band_occupied_[0].value);
    } else {
        next_.occupied.clear();
        for (const auto& band : band_occupied_)
            next_.occupied.insert(next_.occupied.end(), band.value.begin(), band.value.end());
    }
    for (const CellTotals<D>& block : block_totals_) accumulate(totals, block);
}

template <int D>
CollisionOutcome Simulation<D>::collide(QuasiParticles<D>& quasi, long cell) const {
    const LumpState<D>& lumps = now_.lumps;
    const double count = lumps.count[cell];
    const Mat<D> covariance = lumps.covariance_matrix(cell);
    CollisionCell<D> input{count, count / lattice_.cell_volume(),
                           radial_distribution(config_.radial, volume_fraction(count), config_.max_packing),
                           lumps.has_normal() ? lumps.get(lumps.impact_normal, cell) : Vec<D>::Zero(), &covariance};
    if (config_.collision_model == CollisionModel::Paper)
        return paper_collisions<D>(quasi, input, config_, law_, lattice_.cell_volume());
    return kinetic_collisions<D>(quasi, input, config_, law_);
}

// ---------------------------------------------------------------------------------------------
// Reading

template <int D>
void Simulation<D>::get_field(const std::string& name, double* out) const {
    const long cells = lattice_.size();
    const LumpState<D>& lumps = now_.lumps;
    auto each = [&](auto value) {
        for (long c = 0; c < cells; ++c) out[c] = lumps.count[c] > 0 ? value(c) : 0.0;
    };
    auto copy = [&](const std::vector<double>& field) { std::copy(field.begin(), field.end(), out); };
    const char* axes = "xyz";
    if (name == "count") return copy(lumps.count);
    if (name == "volume_fraction") return each([&](long c) { return volume_fraction(lumps.count[c]); });
    if (name == "granular_temperature")
        return each([&](long c) { return lumps.covariance_matrix(c).trace() / D; });  // tr Sigma / D
    if (name == "kinetic_energy")
        return each([&](long c) {
            double sum = 0;
            for (int k = 0; k < lumps.slots; ++k)
                sum += lumps.fraction[lumps.slot(c, k)] * lumps.quasi(c, k).squaredNorm();
            return 0.5 * config_.particle_mass * lumps.count[c] * sum;
        });
    if (name == "drag_work") return copy(now_.diagnostics.drag_work);
    if (name == "collision_work") return copy(now_.diagnostics.collision_work);
    if (name == "collision_count") return copy(now_.diagnostics.collision_count);
    if (name == "solid") {
        for (long c = 0; c < cells; ++c) out[c] = host_.solid[c];
        return;
    }
    for (int a = 0; a < D; ++a) {
        const std::string axis(1, axes[a]);
        if (name == "velocity_" + axis) return each([&](long c) { return lumps.velocity[a][c]; });
        if (name == "mean_velocity_" + axis) return each([&](long c) { return lumps.mean_velocity[a][c]; });
        if (name == "offset_" + axis) return each([&](long c) { return lumps.offset[a][c]; });
        if (name == "sigma_" + axis)
            return each([&](long c) { return std::sqrt(lumps.covariance[packed_index<D>(a, a)][c]); });
        if (name == "fluid_force_" + axis) return copy(now_.diagnostics.fluid_force[a]);
        if (name == "fluid_velocity_" + axis) return copy(host_.fluid_velocity[a]);
    }
    fail(LPM_ERROR_UNKNOWN_NAME, "unknown field '", name, "'");
}

template <int D>
double Simulation<D>::get_real(const std::string& name) const {
    const LumpState<D>& lumps = now_.lumps;
    const Totals& totals = now_.totals;
    const long cells = lattice_.size();
    if (name == "time") return totals.time;
    if (name == "steps") return totals.steps;
    if (name == "particles") {  // the empty cells add +0: the occupied ones give the same sum
        double sum = 0;
        for (const long c : lumps.occupied) sum += lumps.count[c];
        return sum;
    }
    if (name == "particles_added") return totals.particles_added;
    if (name == "particles_out") return totals.particles_out_total();
    if (name == "drag_work_total") return totals.drag_work;
    if (name == "collision_work_total") return totals.collision_work;
    if (name == "ncells") return static_cast<double>(cells);
    const char* axes = "xyz";
    const char* ends[] = {"lo", "hi"};
    for (int a = 0; a < D; ++a) {
        const std::string axis(1, axes[a]);
        if (name == "n" + axis) return static_cast<double>(lattice_.cells[a]);
        for (int e = 0; e < 2; ++e)
            if (name == "particles_out_" + axis + ends[e]) return totals.particles_out[a][e];
    }
    if (name == "kinetic_energy" || name.rfind("momentum_", 0) == 0) {
        double energy = 0;
        Vec<D> momentum = Vec<D>::Zero();
        for (const long c : lumps.occupied) {
            for (int k = 0; k < lumps.slots; ++k) {
                const double particles = lumps.count[c] * lumps.fraction[lumps.slot(c, k)];
                const Vec<D> v = lumps.quasi(c, k);
                energy += particles * v.squaredNorm();
                momentum += particles * v;
            }
        }
        if (name == "kinetic_energy") return 0.5 * config_.particle_mass * energy;
        for (int a = 0; a < D; ++a)
            if (name == std::string("momentum_") + axes[a]) return config_.particle_mass * momentum[a];
    }
    fail(LPM_ERROR_UNKNOWN_NAME, "unknown scalar '", name, "'");
}

// ---------------------------------------------------------------------------------------------
// Checkpoints

std::vector<std::uint8_t> save_checkpoint(const SimulationBase& simulation) {
    ByteWriter out;
    out.put_text(simulation.scene().to_text());
    simulation.write_state(out);
    return frame_checkpoint(out.bytes());
}

std::unique_ptr<SimulationBase> load_checkpoint(const void* buffer, std::size_t size) {
    ByteReader in = open_checkpoint(buffer, size);
    Scene scene;
    try {
        scene.apply_text(in.get_text(), "checkpoint scene");
    } catch (const Error& error) {
        fail(LPM_ERROR_CORRUPT, "checkpoint holds an unreadable scene: ", error.what());
    }
    // the state holds well over 12 doubles per cell: refuse a short buffer before allocating a
    // lattice that a damaged scene text may make enormous
    const Config config = make_config(scene);
    if (static_cast<double>(in.left()) < 12.0 * 8.0 * static_cast<double>(config.cell_count()))
        fail(LPM_ERROR_CORRUPT, "checkpoint holds ", in.left(), " bytes of state, too few for its ",
             config.cell_count(), "-cell lattice");
    std::unique_ptr<SimulationBase> simulation = make_simulation(scene);
    simulation->read_state(in);
    if (in.left() != 0) fail(LPM_ERROR_CORRUPT, "checkpoint has ", in.left(), " unexpected bytes at its end");
    return simulation;
}

template <int D>
void Simulation<D>::write_state(ByteWriter& out) const {
    const LumpState<D>& lumps = now_.lumps;
    out.put<std::uint32_t>(D);
    out.put<std::uint64_t>(static_cast<std::uint64_t>(lumps.cells));
    out.put<std::uint32_t>(static_cast<std::uint32_t>(lumps.slots));
    out.put_array(lumps.count);
    for (const auto& a : lumps.offset) out.put_array(a);
    for (const auto& a : lumps.mean_velocity) out.put_array(a);
    for (const auto& a : lumps.velocity) out.put_array(a);
    for (const auto& a : lumps.covariance) out.put_array(a);
    out.put_array(lumps.fraction);
    for (const auto& a : lumps.quasi_velocity) out.put_array(a);
    out.put_array(now_.diagnostics.drag_work);
    out.put_array(now_.diagnostics.collision_work);
    out.put_array(now_.diagnostics.collision_count);
    for (const auto& a : lumps.impact_normal) out.put_array(a);
    for (const auto& a : now_.diagnostics.fluid_force) out.put_array(a);
    for (const auto& a : host_.fluid_velocity) out.put_array(a);
    out.put_array(host_.solid);
    out.put(now_.totals);
}

template <int D>
void Simulation<D>::read_state(ByteReader& in) {
    Everything state = now_;  // sized for this scene; filled, checked, then taken
    HostFields<D> host = host_;
    if (in.get<std::uint32_t>() != static_cast<std::uint32_t>(D) ||
        in.get<std::uint64_t>() != static_cast<std::uint64_t>(state.lumps.cells) ||
        in.get<std::uint32_t>() != static_cast<std::uint32_t>(state.lumps.slots))
        fail(LPM_ERROR_CORRUPT, "checkpoint state does not match its scene's lattice");
    LumpState<D>& lumps = state.lumps;
    in.get_array(lumps.count, "count");
    for (auto& a : lumps.offset) in.get_array(a, "offset");
    for (auto& a : lumps.mean_velocity) in.get_array(a, "mean_velocity");
    for (auto& a : lumps.velocity) in.get_array(a, "velocity");
    for (auto& a : lumps.covariance) in.get_array(a, "covariance");
    in.get_array(lumps.fraction, "fraction");
    for (auto& a : lumps.quasi_velocity) in.get_array(a, "quasi_velocity");
    in.get_array(state.diagnostics.drag_work, "drag_work");
    in.get_array(state.diagnostics.collision_work, "collision_work");
    in.get_array(state.diagnostics.collision_count, "collision_count");
    for (auto& a : lumps.impact_normal) in.get_array(a, "impact_normal");
    for (auto& a : state.diagnostics.fluid_force) in.get_array(a, "fluid_force");
    for (auto& a : host.fluid_velocity) in.get_array(a, "fluid_velocity");
    in.get_array(host.solid, "solid");
    state.totals = in.get<Totals>();
    long solid_cells = 0;
    for (std::uint8_t flag : host.solid) {
        if (flag > 1) fail(LPM_ERROR_CORRUPT, "checkpoint solid flag ", int(flag), " is not 0 or 1");
        solid_cells += flag;
    }
    // a sealed checkpoint can still hold values no step produces: refuse them, as a damaged one
    auto bad = [](const char* what, long cell) {
        fail(LPM_ERROR_CORRUPT, "checkpoint holds an invalid ", what, " in cell ", cell);
    };
    auto all_finite = [](const std::vector<double>& values) {
        for (double v : values)
            if (!std::isfinite(v)) return false;
        return true;
    };
    const Vec<D> half = 0.5 * lattice_.spacing;
    for (long c = 0; c < lumps.cells; ++c) {
        if (!(lumps.count[c] >= 0) || !std::isfinite(lumps.count[c])) bad("particle count", c);
        if (lumps.count[c] > 0 && host.solid[c]) bad("particle count (a solid cell)", c);
        for (int a = 0; a < D; ++a)
            if (!(lumps.offset[a][c] >= -half[a] && lumps.offset[a][c] < half[a])) bad("offset", c);
        for (int a = 0; a < D; ++a)
            if (!(lumps.covariance[packed_index<D>(a, a)][c] >= 0)) bad("velocity variance", c);
        double total = 0;
        for (int k = 0; k < lumps.slots; ++k) {
            const double q = lumps.fraction[lumps.slot(c, k)];
            if (!(q >= 0 && q <= 1)) bad("quasi-particle fraction", c);
            total += q;
        }
        if (lumps.count[c] > 0 && !(std::fabs(total - 1) < 1e-9)) bad("set of quasi-particle fractions", c);
    }
    bool finite_arrays = true;
    for (const auto& a : lumps.mean_velocity) finite_arrays = finite_arrays && all_finite(a);
    for (const auto& a : lumps.velocity) finite_arrays = finite_arrays && all_finite(a);
    for (const auto& a : lumps.covariance) finite_arrays = finite_arrays && all_finite(a);
    for (const auto& a : lumps.quasi_velocity) finite_arrays = finite_arrays && all_finite(a);
    for (const auto& a : lumps.impact_normal) finite_arrays = finite_arrays && all_finite(a);
    for (const auto& a : host.fluid_velocity) finite_arrays = finite_arrays && all_finite(a);
    for (const auto& a : state.diagnostics.fluid_force) finite_arrays = finite_arrays && all_finite(a);
    finite_arrays = finite_arrays && all_finite(state.diagnostics.drag_work) &&
                    all_finite(state.diagnostics.collision_work) && all_finite(state.diagnostics.collision_count);
    if (!finite_arrays) fail(LPM_ERROR_CORRUPT, "checkpoint holds a non-finite velocity, field or diagnostic");
    const Totals& t = state.totals;
    bool totals_ok = std::isfinite(t.time) && std::isfinite(t.drag_work) && std::isfinite(t.collision_work) &&
                     t.steps >= 0 && t.steps <= 9007199254740992.0 && t.steps == std::floor(t.steps) &&
                     t.particles_added >= 0 && std::isfinite(t.particles_added);
    for (const auto& axis : t.particles_out)
        for (double v : axis) totals_ok = totals_ok && v >= 0 && std::isfinite(v);
    if (!totals_ok) fail(LPM_ERROR_CORRUPT, "checkpoint holds invalid totals (time, steps, counts or work)");
    host.solid_cells = solid_cells;
    state.lumps.rebuild_occupied();
    state.diagnostics.rebuild_written();
    now_ = std::move(state);
    host_.fluid_velocity = std::move(host.fluid_velocity);
    host_.solid = std::move(host.solid);  // the boundaries hold references to these members
    host_.solid_cells = host.solid_cells;
}

template class Simulation<2>;

}  // namespace lpm
