// A simulation: the lattice state and the step pipeline [MODEL §2]. The dimension-generic core
// is Simulation<D>; the C boundary talks to it through SimulationBase, so a 3-D lattice is a
// new instantiation, not a redesign.
#pragma once

#include "boundaries.hpp"
#include "checkpoint.hpp"
#include "collisions.hpp"
#include "config.hpp"
#include "diffusion.hpp"
#include "error.hpp"
#include "forces.hpp"
#include "dispersion.hpp"
#include "lattice.hpp"
#include "recombination.hpp"
#include "scene.hpp"
#include "state.hpp"

#include <memory>
#include <string>
#include <vector>

namespace lpm {

class SimulationBase {
public:
    virtual ~SimulationBase() = default;
    virtual int dimension() const = 0;
    virtual long cell_count() const = 0;
    // Pointers are per component (D of them); every function checks and throws lpm::Error,
    // and changes nothing when it throws.
    // weight == nullptr: one real particle each
    virtual void add_particles(std::size_t count, const double* const* position,
                               const double* const* velocity, const double* weight) = 0;
    virtual void set_field(const std::string& name, const double* values) = 0;
    virtual void step(int steps) = 0;
    virtual void get_field(const std::string& name, double* out) const = 0;
    virtual double get_real(const std::string& name) const = 0;
    virtual const Scene& scene() const = 0;
    // The whole state (the scene is written by the caller, see save_checkpoint).
    virtual void write_state(ByteWriter& out) const = 0;
    virtual void read_state(ByteReader& in) = 0;
};

std::unique_ptr<SimulationBase> make_simulation(const Scene& scene);
std::vector<std::uint8_t> save_checkpoint(const SimulationBase& simulation);
std::unique_ptr<SimulationBase> load_checkpoint(const void* buffer, std::size_t size);

// A piece on its way to recombination (the parallel step sorts them by target cell).
template <int D>
struct Piece {
    long cell;
    double particles;
    Vec<D> velocity;
    Vec<D> offset;
};

// What one source cell adds to the run's totals in one step.
template <int D>
struct CellTotals {
    double drag_work = 0;
    double collision_work = 0;
    std::array<std::array<double, 2>, D> out{};
};

template <int D>
class Simulation final : public SimulationBase {
public:
    Simulation(const Scene& scene, const Config& config);

    int dimension() const override { return D; }
    long cell_count() const override { return lattice_.size(); }
    void add_particles(std::size_t count, const double* const* position,
                       const double* const* velocity, const double* weight) override;
    void set_field(const std::string& name, const double* values) override;
    void step(int steps) override;
    void get_field(const std::string& name, double* out) const override;
    double get_real(const std::string& name) const override;
    const Scene& scene() const override { return scene_; }
    void write_state(ByteWriter& out) const override;
    void read_state(ByteReader& in) override;

private:
    struct Everything {  // what a failed call must restore
        LumpState<D> lumps;
        StepDiagnostics<D> diagnostics;
        Totals totals;
    };

    void step_once();
    void step_blocks(Totals& totals);
    template <class Emit>
    CellTotals<D> advance_cell(long cell, StepDiagnostics<D>& diagnostics, Emit&& emit) const;
    void recombine_cell(long cell, const PieceSums<D>& sums, const NormalSums<D>* normal);
    void collect(long cell, double particles, const Vec<D>& velocity, const Vec<D>& offset);
    void recombine_range(long begin, long end, const long* stale, const long* stale_end,
                         std::vector<long>& occupied);
    void reset_scratch();
    QuasiParticles<D> disperse(const LumpMoments<D>& lump) const;
    void store(LumpState<D>& lumps, long cell, const LumpMoments<D>& lump,
               const QuasiParticles<D>& quasi, const Vec<D>& normal) const;
    CollisionOutcome collide(QuasiParticles<D>& quasi, long cell) const;
    double volume_fraction(double count) const;

    Scene scene_;
    Config config_;
    Lattice<D> lattice_;
    HostFields<D> host_;
    Boundaries<D> boundaries_;
    Everything now_;
    // scratch, reused by every step: no allocation in the steady state
    LumpState<D> next_;
    StepDiagnostics<D> next_diagnostics_;
    std::vector<PieceSums<D>> sums_;
    std::vector<NormalSums<D>> normal_sums_;  // only for collision.normal = paper
    std::vector<std::uint64_t> reached_;      // a bit per cell: its sums hold a piece
    CollisionLaw law_;
    bool track_normal_ = false;
    std::array<DiffusionStencil, D> stencil_;  // per axis, when diffusion is on
    int threads_ = 1;
    DragStep constant_drag_;  // drag off or Stokes: what every quasi-particle's step needs
    // scratch of the step's bands (one band per thread)
    long block_ = 64;                            // cells per block of the canonical piece order
    // Each thread's entries on cache lines of their own: vector headers that two threads update
    // side by side (every push_back) would bounce one line between the cores.
    template <class T>
    struct alignas(64) Padded {
        T value;
    };
    std::vector<Padded<std::vector<Piece<D>>>> pieces_;  // [source band][target band]: pieces leaving their block
    std::vector<CellTotals<D>> block_totals_;            // [block]: its source cells' totals, in cell order
    std::vector<Padded<std::vector<long>>> band_occupied_;  // [band]: the next occupied cells
    std::vector<Padded<std::unique_ptr<Error>>> failure_;   // [band]: the first failure of its thread
    Everything parked_;  // a third state buffer: holds the start of a multi-step call
};

}  // namespace lpm
