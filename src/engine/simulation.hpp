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

#include <cstdint>
#include <memory>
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
    Transport<D>& transport() const { return *transport_; }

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

    Scene scene_;
    Config config_;
    Lattice<D> lattice_;
    Box<D> box_;
    HostFields<D> host_;
    Halo<D> halo_;  // packing = on, distributed: the neighbouring boxes' cells it reads
    bool track_normal_;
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
