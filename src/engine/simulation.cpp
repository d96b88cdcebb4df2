#include "engine/simulation.hpp"

#include "base/error.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>
#include <utility>

namespace lpm {
namespace {

// Quasi-particle slots per cell: 3 of [2.16], plus c6, c7 of the paper's collision split; or the
// 2D+1 sigma points of the conservative dispersion.
int slots_for(const Config& config, int dim) {
    if (config.dispersion == Dispersion::Conservative) return 2 * dim + 1;
    return config.collisions && config.collision_model == CollisionModel::Paper ? 5 : 3;
}

bool tracks_impact_normal(const Config& config) {
    return config.collisions && config.collision_model == CollisionModel::Paper &&
           config.impact_normal == ImpactNormal::Paper;
}

// The stencil's reach per axis, as the diffusion passes build it (engine/diffusion_passes.hpp).
template <int D>
std::array<int, 3> diffusion_reach(const Config& config, const Lattice<D>& lattice) {
    std::array<int, 3> reach{};
    if (!config.diffusion) return reach;
    for (int a = 0; a < D; ++a) reach[static_cast<std::size_t>(a)] = axis_stencil(config, lattice.spacing[a]).reach;
    return reach;
}

}  // namespace

template <int D>
Simulation<D>::Simulation(const Scene& scene, const Config& config, std::unique_ptr<Transport<D>> transport,
                          const Box<D>* box)
    : scene_(scene), config_(config), lattice_(config), box_(box ? *box : Box<D>::of_lattice(lattice_)),
      track_normal_(tracks_impact_normal(config)), reach_(diffusion_reach(config, lattice_)),
      memory_limit_(checked_memory_limit(transport->ranks())), boundaries_(lattice_, host_.solid, host_.solid_cells),
      cell_step_(config_, lattice_, box_, halo_, host_, boundaries_),
      recombiner_(box_, track_normal_, 0.5 * lattice_.spacing, config.dispersion, config.sigma_axes),
      packer_(config_, lattice_, box_, halo_, host_), schedule_(box_, lattice_.size(), config.threads, config.serial_below, config.early_recombination),
      passes_(config_, lattice_, box_, host_, track_normal_, schedule_.bands()), transport_(std::move(transport)) {
    host_.resize(box_.size(), lattice_.size());
    if (!box_.whole && config_.packing) halo_.setup(lattice_, box_, *transport_);
    buffers_.resize(box_.size(), slots_for(config_, D), track_normal_, config_.tracks_work_excess());
}

template <int D>
Simulation<D>::~Simulation() {
    // between calls every buffer is zero outside its lists and the recombiner's sums are zero
    buffers_.release_zeroed();
    recombiner_.release_zeroed();
}

template <int D>
std::vector<Box<D>> Simulation<D>::boxes() const {
    if (const std::vector<Box<D>>* all = transport_->boxes()) return *all;
    return {box_};
}

// ---------------------------------------------------------------------------------------------
// The step pipeline [MODEL §2]: stages 1-3 per occupied cell (collisions, forces, displacement
// and boundaries: engine/cell_step.hpp), the pieces that leave the box handed over, stage 4
// (diffusion: engine/diffusion_passes.hpp), stage 5 (recombination: engine/recombiner.hpp), the
// totals reduced, and the new state committed. The schedule (engine/schedule.hpp) decides which thread does what.

template <int D>
void Simulation<D>::step_once() {
    Totals totals = buffers_.now.totals;
    const double step_number = totals.steps + 1;  // names the step in error messages
    // before each step: a step's pieces come from the cells occupied at its start, so this bound
    // is that step's own (a bound over the whole call would have to assume every cell occupied)
    check_memory(static_cast<long>(buffers_.now.lumps.occupied.size()), "step", step_number);
    try {
        // packing = on, distributed: the neighbouring boxes' cells the contact reads
        if (config_.packing && !box_.whole)
            collectively(*transport_, [&] { halo_.refresh(buffers_.now.lumps, host_, *transport_); });
        schedule_.run(buffers_.now.lumps, step_number, cell_step_, recombiner_, passes_, buffers_.next,
                      buffers_.next_diagnostics, *transport_);
        if (config_.packing) packer_.pack(buffers_.next, step_number, *transport_);  // 6. packing (engine/packer.hpp)
    } catch (...) {
        recombiner_.reset();
        passes_.reset();
        buffers_.clear_next();
        throw;
    }
    StepSums<D> sums = schedule_.step_sums();
    sum_over_boxes(*transport_, sums.sum);  // every box's exact sums: the same bits for any tiling
    accumulate(totals, sums);
    if (!std::isfinite(totals.drag_work) || !std::isfinite(totals.collision_work)) {
        recombiner_.reset();
        passes_.reset();
        buffers_.clear_next();
        fail(Errc::numerical, "the drag or collision work became non-finite during step ", step_number);
    }
    totals.steps += 1;
    totals.time = totals.steps * config_.dt;
    buffers_.commit(totals);
}

// Rollback without copying (engine/rollback.hpp): one step is transactional by itself; a longer
// call parks its start in a third buffer that its later steps never write.
template <int D>
void Simulation<D>::step(int steps) {
    if (steps < 0) fail(Errc::invalid_value, "nsteps must be >= 0, got ", steps);
    if (steps == 0) return;
    if (steps == 1) return step_once();
    const Totals totals_at_start = buffers_.now.totals;
    step_once();  // now the start state sits in `next`
    buffers_.park_start();
    try {
        for (int s = 1; s < steps; ++s) step_once();
    } catch (...) {
        buffers_.restore_start(totals_at_start);
        throw;
    }
}

// ---------------------------------------------------------------------------------------------
// Changes from the host

template <int D>
void Simulation<D>::check_capacity(double particles, long solid_cells, const char* what) const {
    if (!config_.packing) return;
    const double cells = static_cast<double>(lattice_.size() - solid_cells);
    const double capacity = packer_.capacity() * cells;
    if (is_over(particles, capacity))
        fail(Errc::invalid_value, what, ": the lattice would hold ", particles, " particles, more than the ",
             capacity, " its ", cells, " cells that are not solid hold at packing.limit = ", config_.packing_limit);
}

template <int D>
void Simulation<D>::place_lumps(const std::vector<PlacedLump<D>>& placed, double particles_added) {
    const Totals& totals = buffers_.now.totals;
    check_capacity(totals.particles_added - totals.particles_out_total() + particles_added, host_.solid_cells,
                   "adding these particles is refused");
    LumpState<D>& lumps = buffers_.now.lumps;
    long joining = 0;  // placed cells that held nothing
    auto at = lumps.occupied.begin();
    for (const PlacedLump<D>& result : placed) {
        at = std::lower_bound(at, lumps.occupied.end(), result.cell);
        joining += at == lumps.occupied.end() || *at != result.cell;
    }
    check_memory(static_cast<long>(lumps.occupied.size()) + joining, "adding these particles");
    // the occupied cells after the addition (allocated before anything changes)
    std::vector<long> occupied;
    occupied.reserve(lumps.occupied.size() + placed.size());
    auto held = lumps.occupied.begin();
    for (const PlacedLump<D>& result : placed) {  // both ascending: a merge
        for (; held != lumps.occupied.end() && *held < result.cell; ++held) occupied.push_back(*held);
        if (held != lumps.occupied.end() && *held == result.cell) ++held;
        occupied.push_back(result.cell);
    }
    occupied.insert(occupied.end(), held, lumps.occupied.end());
    // nothing can fail from here on
    for (const PlacedLump<D>& result : placed)
        lumps.store(result.cell, result.lump, disperse(config_.dispersion, config_.sigma_axes, result.lump), result.normal);
    lumps.occupied.swap(occupied);
    buffers_.now.totals.particles_added += particles_added;
}

template <int D>
void Simulation<D>::set_solid(const double* values) {
    const long cells = box_.size();
    const LumpState<D>& lumps = buffers_.now.lumps;
    std::vector<std::uint8_t> mine(static_cast<std::size_t>(cells));
    collectively(*transport_, [&] {
        for (long c = 0; c < cells; ++c) {
            if (values[c] != 0 && values[c] != 1)
                fail(Errc::invalid_value, "field 'solid' takes 0 or 1, got ", values[c], " at cell ", box_.global_index(c));
            if (values[c] == 1 && lumps.count[c] > 0)
                fail(Errc::invalid_value, "cell ", box_.global_index(c), " holds ", lumps.count[c],
                     " particles and cannot be made solid");
            mine[static_cast<std::size_t>(c)] = values[c] == 1 ? 1 : 0;
        }
    });
    // the whole lattice's mask: every box's part
    const std::vector<std::uint8_t> solid = gather_lattice_bytes(*transport_, mine, lattice_.size());
    long solid_cells = 0;
    for (std::uint8_t flag : solid) solid_cells += flag;
    const Totals& totals = buffers_.now.totals;
    check_capacity(totals.particles_added - totals.particles_out_total(), solid_cells,
                   "this solid mask is refused");
    // in place: the boundaries hold references to these members
    std::copy(solid.begin(), solid.end(), host_.solid.begin());
    host_.solid_cells = solid_cells;
}

template <int D>
void Simulation<D>::set_fluid_velocity(int axis, const double* values) {
    std::copy(values, values + box_.size(), host_.fluid_velocity[axis].begin());
}

template <int D>
void Simulation<D>::restore(SimulationState<D>&& state, HostFields<D>&& host) {
    state.lumps.rebuild_occupied();
    // this box's part only: a load is not yet collective here (the first step checks the rest)
    const MemoryBound bound = memory_bound_of(memory_inputs(box_, static_cast<double>(state.lumps.occupied.size()), 0,
                                                            retained_bytes()));
    if (bound.total() > memory_limit_) refuse_memory(bound, memory_limit_, "this checkpoint is refused");
    state.diagnostics.rebuild_written();
    // a checkpoint may hold values in empty cells that no step leaves there (nothing reads them):
    // zeroed, so that every buffer is zero outside its occupied cells
    state.lumps.clear_empty_cells();
    buffers_.now = std::move(state);
    host_.fluid_velocity = std::move(host.fluid_velocity);
    host_.solid = std::move(host.solid);  // the boundaries hold references to these members
    host_.solid_cells = host.solid_cells;
}

// ---------------------------------------------------------------------------------------------
// The memory bound (engine/memory_bound.hpp)

template <int D>
MemoryInputs Simulation<D>::memory_inputs(const Box<D>& box, double occupied, double elsewhere,
                                          double retained) const {
    MemoryInputs in;
    in.dim = D;
    in.lattice_cells = static_cast<double>(lattice_.size());
    in.box_cells = static_cast<double>(box.size());
    if (!box.whole && config_.packing) {  // the halo's cells: kDepth around the box, within the lattice
        double padded = 1;
        for (int a = 0; a < D; ++a)
            padded *= static_cast<double>(std::min(box.extent[a] + 2 * Halo<D>::kDepth, lattice_.cells[a]));
        in.halo_cells = padded - in.box_cells;
    }
    in.slots = slots_for(config_, D);
    in.occupied = occupied;
    in.occupied_elsewhere = elsewhere;
    in.bands = bands_for_threads(resolve_threads(config_.threads));  // (before schedule_ is made, too)
    in.reach = reach_;
    in.diffusion = config_.diffusion;
    for (int a = 0; a < D; ++a) in.extent[static_cast<std::size_t>(a)] = static_cast<double>(box.extent[a]);
    in.distributed = !box.whole;
    in.packing = config_.packing;
    in.slab_landing = config_.landing == LandingShape::Cell;
    in.fans = config_.packing && config_.drag == Drag::Hindered;
    in.track_normal = track_normal_;
    in.work_excess = config_.tracks_work_excess();
    in.retained = retained;
    in.piece_bytes = sizeof(Piece<D>);
    in.keyed_bytes = static_cast<double>(Schedule<D>::keyed_bytes());
    in.band_bytes = static_cast<double>(Schedule<D>::band_bytes() + DiffusionPasses<D>::band_bytes());
    in.sums_bytes = static_cast<double>(SumsArray<D>::cell_bytes());
    in.normal_sums_bytes = sizeof(NormalSums<D>);
    in.transfer_bytes = static_cast<double>(Packer<D>::transfer_bytes());
    in.pending_bytes = static_cast<double>(Packer<D>::pending_bytes());
    return in;
}

template <int D>
double Simulation<D>::checked_memory_limit(int ranks) const {
    const double limit = config_.memory_limit > 0 ? config_.memory_limit : automatic_memory_limit(ranks);
    // the state with no particles: the fixed arrays alone (growth comes with the particles)
    const MemoryBound bound = memory_bound_of(memory_inputs(box_, 0, 0, 0));
    if (bound.total() > limit) refuse_memory(bound, limit, "this scene is refused");
    return limit;
}

template <int D>
std::vector<std::pair<MemoryBound, double>> Simulation<D>::every_box_bound(long occupied) const {
    const double retained = retained_bytes();
    if (!transport_->distributed())
        return {{memory_bound_of(memory_inputs(box_, static_cast<double>(occupied), 0, retained)), memory_limit_}};
    // every box's occupied cells, retained bytes and limit, to every box
    const double mine[3] = {static_cast<double>(occupied), retained, memory_limit_};
    std::vector<std::uint8_t> bytes(sizeof mine), all;
    std::memcpy(bytes.data(), mine, sizeof mine);
    transport_->all_gather(bytes, all, nullptr);
    const std::vector<Box<D>>& every = *transport_->boxes();
    std::vector<std::array<double, 3>> given(every.size());
    double occupied_everywhere = 0;
    for (std::size_t r = 0; r < every.size(); ++r) {
        std::memcpy(given[r].data(), all.data() + r * sizeof mine, sizeof mine);
        occupied_everywhere += given[r][0];
    }
    std::vector<std::pair<MemoryBound, double>> bounds;
    for (std::size_t r = 0; r < every.size(); ++r)
        bounds.push_back({memory_bound_of(memory_inputs(every[r], given[r][0], occupied_everywhere - given[r][0],
                                                        given[r][1])),
                          given[r][2]});
    return bounds;
}

template <int D>
MemoryBound Simulation<D>::memory_bound() const {
    const long occupied = static_cast<long>(buffers_.now.lumps.occupied.size());
    return every_box_bound(occupied)[transport_->distributed() ? static_cast<std::size_t>(transport_->rank()) : 0].first;
}

template <int D>
void Simulation<D>::check_memory(long occupied, const char* what, double step_number) const {
    // the message only when refused: this runs before every step
    auto refused = [&](const std::pair<MemoryBound, double>& bound, std::size_t rank) {
        std::string text = what;
        if (step_number > 0) text += " " + std::to_string(static_cast<long long>(step_number));
        text += " is refused";
        if (transport_->distributed()) text += " (on rank " + std::to_string(rank) + ")";
        refuse_memory(bound.first, bound.second, text);
    };
    if (!transport_->distributed()) {
        const MemoryBound bound =
            memory_bound_of(memory_inputs(box_, static_cast<double>(occupied), 0, retained_bytes()));
        if (bound.total() > memory_limit_) refused({bound, memory_limit_}, 0);
        return;
    }
    const auto bounds = every_box_bound(occupied);
    for (std::size_t r = 0; r < bounds.size(); ++r)  // the first box over its limit, the same on every box
        if (bounds[r].first.total() > bounds[r].second) refused(bounds[r], r);
}

template class Simulation<2>;
template class Simulation<3>;

}  // namespace lpm
