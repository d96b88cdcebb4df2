#include "api/any_simulation.hpp"

#include "base/error.hpp"
#include "engine/distributed_transport.hpp"
#include "engine/simulation.hpp"
#include "io/binning.hpp"
#include "io/checkpoint_format.hpp"
#include "io/checkpoint_state.hpp"
#include "io/fields.hpp"
#include "scene/config.hpp"

#include <cstring>

namespace lpm {
namespace {

template <int D>
class SimulationOf final : public AnySimulation {
public:
    SimulationOf(const Scene& scene, const Config& config, std::unique_ptr<Transport<D>> transport = nullptr,
                 const Box<D>* box = nullptr)
        : simulation_(scene, config, transport ? std::move(transport) : std::make_unique<SerialTransport<D>>(), box) {}

    int dimension() const override { return D; }
    long cell_count() const override { return simulation_.box().size(); }
    void add_particles(std::size_t count, const double* const* position, const double* const* velocity,
                       const double* weight) override {
        lpm::add_particles(simulation_, count, position, velocity, weight);
    }
    void set_field(const std::string& name, const double* values) override {
        lpm::set_field(simulation_, name, values);
    }
    void step(int steps) override { simulation_.step(steps); }
    void get_field(const std::string& name, double* out) const override { lpm::get_field(simulation_, name, out); }
    double get_real(const std::string& name) const override { return lpm::get_real(simulation_, name); }
    std::vector<std::uint8_t> save() const override { return save_checkpoint(simulation_); }
    void box(long lo[3], long hi[3]) const override {
        const Box<D>& box = simulation_.box();
        for (int a = 0; a < 3; ++a) {
            lo[a] = a < D ? box.lo[a] : 0;
            hi[a] = a < D ? box.lo[a] + box.extent[a] : 1;
        }
    }
    bool distributed() const override { return simulation_.transport().distributed(); }
    int rank() const override { return simulation_.transport().rank(); }
    void agree(const Error* local) const override {
        if (const Error* agreed = simulation_.transport().agree(local, 0)) throw Error(*agreed);
    }
    void load_state(ByteReader& in) { read_state(simulation_, in); }

private:
    Simulation<D> simulation_;
};

// The one place where the scene's dimension becomes a type; `state`, when given, is read into it.
std::unique_ptr<AnySimulation> make_of_dimension(const Scene& scene, const Config& config, ByteReader* state) {
    if (config.dim == 2) {
        auto simulation = std::make_unique<SimulationOf<2>>(scene, config);
        if (state) simulation->load_state(*state);
        return simulation;
    }
    auto simulation = std::make_unique<SimulationOf<3>>(scene, config);
    if (state) simulation->load_state(*state);
    return simulation;
}

// Every rank's box from the ranks' lo and hi (checked the same way on every rank), or a
// balanced tiling where every rank passed none.
template <int D>
std::vector<Box<D>> gather_boxes(Communicator& communicator, const Lattice<D>& lattice, const long* lo,
                                 const long* hi) {
    std::int64_t mine[7] = {lo != nullptr && hi != nullptr, 0, 0, 0, 0, 0, 0};
    for (int a = 0; a < 3 && mine[0]; ++a) {
        mine[1 + a] = lo[a];
        mine[4 + a] = hi[a];
    }
    std::vector<std::uint8_t> bytes(sizeof mine), all;
    std::memcpy(bytes.data(), mine, sizeof mine);
    std::vector<std::size_t> sizes;
    communicator.all_gather(bytes, all, sizes);
    const std::size_t ranks = sizes.size();
    std::vector<std::array<std::int64_t, 7>> given(ranks);
    long with_box = 0;
    for (std::size_t r = 0; r < ranks; ++r) {
        std::memcpy(given[r].data(), all.data() + r * sizeof mine, sizeof mine);
        with_box += given[r][0] != 0;
    }
    if (with_box == 0) return balanced_tiling(lattice, static_cast<int>(ranks));
    if (with_box != static_cast<long>(ranks))
        fail(Errc::null_argument, "lo and hi are NULL on ", static_cast<long>(ranks) - with_box, " of ", ranks,
             " ranks: either every rank passes its box or none does (a balanced tiling)");
    std::vector<Box<D>> boxes;
    for (std::size_t r = 0; r < ranks; ++r) {
        std::array<long, D> box_lo{}, box_hi{};
        for (int a = 0; a < D; ++a) {
            box_lo[a] = static_cast<long>(given[r][1 + static_cast<std::size_t>(a)]);
            box_hi[a] = static_cast<long>(given[r][4 + static_cast<std::size_t>(a)]);
            if (box_hi[a] < box_lo[a])
                fail(Errc::invalid_value, "rank ", r, "'s box has hi < lo on axis ", "xyz"[a]);
        }
        if (D == 2 && (given[r][3] != 0 || given[r][6] != 1))
            fail(Errc::invalid_value, "rank ", r, "'s box has lo[2] = ", given[r][3], ", hi[2] = ", given[r][6],
                 " on a 2-D lattice (they must be 0 and 1)");
        boxes.push_back(Box<D>::part_of(lattice, box_lo, box_hi));
    }
    check_tiling<D>(boxes, lattice.cells);
    return boxes;
}

template <int D>
std::unique_ptr<AnySimulation> make_distributed_of(const Scene& scene, const Config& config, ByteReader* state,
                                                   std::shared_ptr<Communicator> communicator, const long* lo,
                                                   const long* hi) {
    const Lattice<D> lattice(config);
    std::vector<Box<D>> boxes = gather_boxes<D>(*communicator, lattice, lo, hi);
    const Box<D> box = boxes[static_cast<std::size_t>(communicator->rank())];
    // what may fail on one rank only (memory, a damaged state read the same everywhere) is agreed
    auto transport = std::make_unique<DistributedTransport<D>>(communicator, std::move(boxes));
    DistributedTransport<D>* agreement = transport.get();
    std::unique_ptr<SimulationOf<D>> simulation;
    std::unique_ptr<Error> local;
    try {
        simulation = std::make_unique<SimulationOf<D>>(scene, config, std::move(transport), &box);
        if (state) simulation->load_state(*state);
    } catch (...) {
        local = current_failure();
    }
    // the simulation (if made) owns the transport; else a stand-in agrees for this rank
    std::unique_ptr<DistributedTransport<D>> stand_in;
    if (!simulation) {
        stand_in = std::make_unique<DistributedTransport<D>>(communicator, std::vector<Box<D>>{box});
        agreement = stand_in.get();
    }
    if (const Error* agreed = agreement->agree(local.get(), 0)) throw Error(*agreed);
    return simulation;
}

}  // namespace

std::unique_ptr<AnySimulation> make_simulation(const Scene& scene) {
    return make_of_dimension(scene, make_config(scene), nullptr);
}

std::unique_ptr<AnySimulation> load_checkpoint(const void* buffer, std::size_t size) {
    ByteReader in = open_checkpoint(buffer, size);
    Config config;
    const Scene scene = read_checkpoint_scene(in, config);
    return make_of_dimension(scene, config, &in);
}

std::unique_ptr<AnySimulation> make_distributed(const Scene* scene, const std::vector<std::uint8_t>* checkpoint,
                                                std::shared_ptr<Communicator> communicator, const long* lo,
                                                const long* hi) {
    if (!checkpoint) {
        const Config config = make_config(*scene);  // the same scene on every rank: the same answer
        if (config.dim == 2) return make_distributed_of<2>(*scene, config, nullptr, communicator, lo, hi);
        return make_distributed_of<3>(*scene, config, nullptr, communicator, lo, hi);
    }
    // rank 0's bytes to every rank, then every rank reads them the same way
    std::vector<std::uint8_t> bytes = *checkpoint;
    communicator->broadcast(bytes);
    ByteReader in = open_checkpoint(bytes.data(), bytes.size());
    Config config;
    const Scene loaded = read_checkpoint_scene(in, config);
    if (config.dim == 2) return make_distributed_of<2>(loaded, config, &in, communicator, lo, hi);
    return make_distributed_of<3>(loaded, config, &in, communicator, lo, hi);
}

}  // namespace lpm
