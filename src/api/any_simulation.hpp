// What an lpm_sim handle holds: one simulation of either dimension behind one interface, so the
// entry points in capi.cpp need not know D. Each function forwards to the engine (stepping,
// host fields) or to io/ (binning, fields and scalars by name, checkpoints); each throws
// lpm::Error and changes nothing when it throws.
#pragma once

#include "base/error.hpp"
#include "engine/communicator.hpp"
#include "scene/scene.hpp"

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace lpm {

class AnySimulation {
public:
    virtual ~AnySimulation() = default;
    virtual int dimension() const = 0;
    virtual long cell_count() const = 0;
    // Pointers are per component (dimension() of them); weight == nullptr: one particle each.
    virtual void add_particles(std::size_t count, const double* const* position, const double* const* velocity,
                               const double* weight) = 0;
    virtual void set_field(const std::string& name, const double* values) = 0;
    virtual void step(int steps) = 0;
    virtual void get_field(const std::string& name, double* out) const = 0;
    virtual double get_real(const std::string& name) const = 0;
    // Collective on a distributed lattice: the whole checkpoint on rank 0, empty elsewhere.
    virtual std::vector<std::uint8_t> save() const = 0;
    // The box of the global lattice it holds (lo, hi: 3 entries; 0 and 1 on a 2-D lattice's z).
    virtual void box(long lo[3], long hi[3]) const = 0;
    // One of several boxes of a distributed lattice.
    virtual bool distributed() const = 0;
    virtual int rank() const = 0;
    // Collective on a distributed lattice: throws the failure every box agrees on (the local one
    // on a serial lattice), if any.
    virtual void agree(const Error* local) const = 0;
};

// A simulation of the scene (checked and typed by make_config).
std::unique_ptr<AnySimulation> make_simulation(const Scene& scene);
// The simulation a checkpoint holds.
std::unique_ptr<AnySimulation> load_checkpoint(const void* buffer, std::size_t size);

// Collective over `communicator`: this rank's box lo <= index < hi of a distributed lattice
// (lo = hi = nullptr on every rank: a balanced tiling). `checkpoint` (rank 0's bytes; ignored
// elsewhere), when given, is the state to start from, and then `scene` is ignored.
std::unique_ptr<AnySimulation> make_distributed(const Scene* scene, const std::vector<std::uint8_t>* checkpoint,
                                                std::shared_ptr<Communicator> communicator, const long* lo,
                                                const long* hi);

}  // namespace lpm
