// A simulation of one lattice box: the scene, the lattice, the host's fields, the state
// buffers, and the step pipeline that takes the state from one step to the next [MODEL §2].
// Dimension-generic (D = 2 now; D = 3 is a new instantiation, not a redesign). Everything that
// crosses the box goes through its Transport (engine/transport.hpp).
//
// Every function that changes something is all or nothing: it throws lpm::Error and changes
// nothing, or it succeeds. Reading fields and scalars by name, binning host particles and the
// checkpoint's state are in io/, over the accessors below.
#pragma once

#include "base/vec.hpp"
#include "engine/box.hpp"
#include "engine/cell_step.hpp"
#include "engine/diffusion_passes.hpp"
#include "engine/halo.hpp"
#include "engine/host_fields.hpp"
#include "engine/memory_bound.hpp"
#include "engine/packer.hpp"
#include "engine/recombiner.hpp"
#include "engine/rollback.hpp"
#include "engine/schedule.hpp"
#include "engine/transport.hpp"
#include "model/boundaries.hpp"
#include "model/lattice.hpp"
#include "model/recombination.hpp"
#include "scene/config.hpp"
#include "scene/scene.hpp"

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace lpm {

// A new lump for one cell, made from host particles and what the cell held (io/binning.cpp).
template <int D>
struct PlacedLump {
    long cell;
    LumpMoments<D> lump;
    Vec<D> normal;  // the impact normal of [3.19], when the state tracks it
};

template <int D>
class Simulation {
public:
    // `box`: the part of the lattice this simulation holds, with `transport` to the others
    // (default: the whole lattice, alone).
    Simulation(const Scene& scene, const Config& config,
               std::unique_ptr<Transport<D>> transport = std::make_unique<SerialTransport<D>>(),
               const Box<D>* box = nullptr);
    // Frees the state's arrays by what it knows is written (base/cell_array.hpp, free_zeroed).
    ~Simulation();
    Simulation(const Simulation&) = delete;
    Simulation& operator=(const Simulation&) = delete;

    const Scene& scene() const { return scene_; }
    const Config& config() const { return config_; }
    const Lattice<D>& lattice() const { return lattice_; }  // the global lattice
    const Box<D>& box() const { return box_; }
    // every rank's box, in rank order (one: this box, on a serial lattice)
    std::vector<Box<D>> boxes() const;
    const HostFields<D>& host() const { return host_; }
    const SimulationState<D>& state() const { return buffers_.now; }
    // the impact normal of [3.19] is part of the state (collision.normal = paper)
    bool tracks_normal() const { return track_normal_; }
    // Whether a step runs stages 2-3 as batches (CellStep::batched).
    bool batches_kicks() const { return cell_step_.batched(); }
    // The steps that recombined their blocks early, and the attempts a late piece discarded
    // (engine/early_recombination.hpp).
    long early_steps() const { return schedule_.early_steps(); }
    long late_steps() const { return schedule_.late_steps(); }
    Transport<D>& transport() const { return *transport_; }
    // memory.limit resolved (0 in the scene: automatic), in bytes
    double memory_limit() const { return memory_limit_; }
    // The bound of the next step's heap on this box (engine/memory_bound.hpp); collective on a
    // distributed lattice (the pieces that may arrive depend on the other boxes).
    MemoryBound memory_bound() const;

    // The recombiner, whose sums are all zero between steps: binning (io/binning.cpp) collects
    // the host's particles into them, and leaves them zero again.
    Recombiner<D>& idle_recombiner() { return recombiner_; }

    // `steps` steps; on failure the state is the one before the call.
    void step(int steps);
    // New lumps, ascending by (box) cell, for cells that are not solid, and the particles they
    // add to the whole lattice.
    void place_lumps(const std::vector<PlacedLump<D>>& placed, double particles_added);
    // The host's fields, per cell of the box: `solid` takes 0 or 1 per cell, and no cell that
    // holds particles may become solid (collective); `fluid_velocity` is component `axis` of u.
    void set_solid(const double* values);
    void set_fluid_velocity(int axis, const double* values);
    // A checked state (io/checkpoint_state.cpp) replaces the current one.
    void restore(SimulationState<D>&& state, HostFields<D>&& host);

private:
    void step_once();
    // packing = on: the particles the lattice can hold at the limit, with `solid_cells` solid
    void check_capacity(double particles, long solid_cells, const char* what) const;
    // The bound's inputs for `box` (this one or another rank's) with `occupied` cells.
    MemoryInputs memory_inputs(const Box<D>& box, double occupied, double elsewhere, double retained) const;
    // what the schedule's files and the transport's messages keep from earlier steps
    double retained_bytes() const { return schedule_.retained_bytes() + transport_->retained_bytes(); }
    // memory.limit resolved, and the fixed part of the bound checked against it (at create)
    double checked_memory_limit(int ranks) const;
    // Refuses (Errc::out_of_memory, nothing changed) a state of `occupied` cells on this box whose
    // step could need more than memory.limit on any box; the message begins "`what` [step_number]
    // is refused". Collective on a distributed lattice: every box sees every box's numbers, so
    // all reach the same decision.
    void check_memory(long occupied, const char* what, double step_number = 0) const;
    // Every box's bound for this box's `occupied` cells (one on a serial lattice), with its limit.
    std::vector<std::pair<MemoryBound, double>> every_box_bound(long occupied) const;

    Scene scene_;
    Config config_;
    Lattice<D> lattice_;
    Box<D> box_;
    HostFields<D> host_;
    Halo<D> halo_;  // packing = on, distributed: the neighbouring boxes' cells it reads
    bool track_normal_;
    std::array<int, 3> reach_;  // diffusion's shifts per axis (0: none), for the memory bound
    double memory_limit_;
    Boundaries<D> boundaries_;
    CellStep<D> cell_step_;
    Recombiner<D> recombiner_;
    Packer<D> packer_;
    Schedule<D> schedule_;
    DiffusionPasses<D> passes_;  // stage 4, diffusion = on
    std::unique_ptr<Transport<D>> transport_;
    StateBuffers<D> buffers_;
};

}  // namespace lpm
