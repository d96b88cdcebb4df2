#include "api/any_simulation.hpp"

#include "base/error.hpp"
#include "engine/simulation.hpp"
#include "io/binning.hpp"
#include "io/checkpoint_format.hpp"
#include "io/checkpoint_state.hpp"
#include "io/fields.hpp"
#include "scene/config.hpp"

namespace lpm {
namespace {

template <int D>
class SimulationOf final : public AnySimulation {
public:
    SimulationOf(const Scene& scene, const Config& config) : simulation_(scene, config) {}

    int dimension() const override { return D; }
    long cell_count() const override { return simulation_.lattice().size(); }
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

}  // namespace lpm
