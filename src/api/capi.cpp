// The C boundary: the only place where C meets C++. Every entry point is wrapped so that no
// exception crosses it; each failure becomes a status and a thread-local message.
#include "lpm/lpm.h"

#include "api/guarded.hpp"
#include "api/handles.hpp"
#include "api/status.hpp"
#include "base/error.hpp"
#include "io/checkpoint_format.hpp"
#include "scene/parameters.hpp"
#include "scene/scene.hpp"

#include <cmath>
#include <cstring>
#include <new>
#include <string>
#include <vector>

namespace lpm::api {
thread_local std::string last_error_message;
}  // namespace lpm::api

namespace {

using lpm::api::checked_everywhere;
using lpm::api::guarded;
using lpm::api::require;
using lpm::api::require_cells;

// What lpm_scene_parameter_info hands out beyond the table's own static strings: built once,
// kept for the life of the library.
struct ParameterText {
    std::string default_value;
    std::string allowed;
};

const std::vector<ParameterText>& parameter_texts() {
    static const std::vector<ParameterText> texts = [] {
        const lpm::Scene fresh;  // its text() of an unset parameter is the canonical default
        std::vector<ParameterText> list;
        for (const lpm::ParamSpec& spec : lpm::parameter_table())
            list.push_back({fresh.text(spec.name), lpm::allowed_text(spec)});
        return list;
    }();
    return texts;
}

}  // namespace

extern "C" {

const char* lpm_version_string(void) { return LPM_VERSION_STRING; }

const char* lpm_status_name(lpm_status status) {
    switch (status) {
        case LPM_OK: return "OK";
        case LPM_ERROR_NULL_ARGUMENT: return "ERROR_NULL_ARGUMENT";
        case LPM_ERROR_INVALID_VALUE: return "ERROR_INVALID_VALUE";
        case LPM_ERROR_UNKNOWN_NAME: return "ERROR_UNKNOWN_NAME";
        case LPM_ERROR_PARSE: return "ERROR_PARSE";
        case LPM_ERROR_MISSING_PARAMETER: return "ERROR_MISSING_PARAMETER";
        case LPM_ERROR_INCOMPATIBLE: return "ERROR_INCOMPATIBLE";
        case LPM_ERROR_UNSTABLE: return "ERROR_UNSTABLE";
        case LPM_ERROR_SIZE_MISMATCH: return "ERROR_SIZE_MISMATCH";
        case LPM_ERROR_OUTSIDE_LATTICE: return "ERROR_OUTSIDE_LATTICE";
        case LPM_ERROR_NUMERICAL: return "ERROR_NUMERICAL";
        case LPM_ERROR_IO: return "ERROR_IO";
        case LPM_ERROR_OUT_OF_MEMORY: return "ERROR_OUT_OF_MEMORY";
        case LPM_ERROR_CORRUPT: return "ERROR_CORRUPT";
        case LPM_ERROR_VERSION: return "ERROR_VERSION";
        case LPM_ERROR_UNSUPPORTED: return "ERROR_UNSUPPORTED";
        case LPM_ERROR_INTERNAL: return "ERROR_INTERNAL";
    }
    return "UNKNOWN_STATUS";
}

const char* lpm_last_error(void) { return lpm::api::last_error_message.c_str(); }

lpm_status lpm_scene_create(lpm_scene** scene) {
    return guarded("lpm_scene_create", [&] {
        require(scene, "scene (output pointer)");
        *scene = new lpm_scene();
    });
}

void lpm_scene_destroy(lpm_scene* scene) { delete scene; }

lpm_status lpm_scene_set(lpm_scene* scene, const char* name, const char* value) {
    return guarded("lpm_scene_set", [&] {
        require(scene, "scene");
        require(name, "name");
        require(value, "value");
        scene->scene.set(name, value);
    });
}

lpm_status lpm_scene_set_real(lpm_scene* scene, const char* name, double value) {
    return guarded("lpm_scene_set_real", [&] {
        require(scene, "scene");
        require(name, "name");
        scene->scene.set_real(name, value);
    });
}

lpm_status lpm_scene_get(const lpm_scene* scene, const char* name, char* buffer, size_t capacity,
                         size_t* length) {
    return guarded("lpm_scene_get", [&] {
        require(scene, "scene");
        require(name, "name");
        require(buffer, "buffer");
        const std::string text = scene->scene.text(name);
        if (text.size() + 1 > capacity)
            lpm::fail(lpm::Errc::size_mismatch, "buffer of ", capacity, " bytes is too small for '",
                      text, "' (", text.size() + 1, " needed)");
        std::memcpy(buffer, text.c_str(), text.size() + 1);
        if (length) *length = text.size();
    });
}

lpm_status lpm_scene_load(lpm_scene* scene, const char* path) {
    return guarded("lpm_scene_load", [&] {
        require(scene, "scene");
        require(path, "path");
        scene->scene.load_file(path);
    });
}

size_t lpm_scene_parameter_count(void) {
    try {
        return lpm::parameter_table().size();
    } catch (...) {  // the table could not be built (out of memory)
        return 0;
    }
}

lpm_status lpm_scene_parameter_info(size_t index, const char** name, const char** kind,
                                    const char** default_value, const char** allowed,
                                    const char** description) {
    return guarded("lpm_scene_parameter_info", [&] {
        const auto& table = lpm::parameter_table();
        const auto& texts = parameter_texts();
        if (index >= table.size())
            lpm::fail(lpm::Errc::invalid_value, "index ", index, " is out of range: there are ",
                      table.size(), " parameters");
        const lpm::ParamSpec& spec = table[index];
        if (name) *name = spec.name;
        if (kind) *kind = lpm::kind_name(spec.kind);
        if (default_value) *default_value = texts[index].default_value.c_str();
        if (allowed) *allowed = texts[index].allowed.c_str();
        if (description) *description = spec.meaning;
    });
}

lpm_status lpm_sim_create(const lpm_scene* scene, lpm_sim** sim) {
    return guarded("lpm_sim_create", [&] {
        require(scene, "scene");
        require(sim, "sim (output pointer)");
        auto created = std::make_unique<lpm_sim>();
        created->impl = lpm::make_simulation(scene->scene);
        *sim = created.release();
    });
}

void lpm_sim_destroy(lpm_sim* sim) { delete sim; }

// lpm_sim_add_particles and lpm_sim_add_parcels: one implementation, each reporting its own name.
static lpm_status add_parcels(const char* function, lpm_sim* sim, size_t count, const double* x, const double* y,
                              const double* z, const double* vx, const double* vy, const double* vz,
                              const double* weight) {
    return guarded(function, [&] {
        require(sim, "sim");
        checked_everywhere(sim, [&] {
            if (sim->impl->dimension() == 2 && (z || vz))
                lpm::fail(lpm::Errc::invalid_value, "z and vz must be NULL on a 2-D lattice");
            if (count == 0) return;
            require(x, "x");
            require(y, "y");
            require(vx, "vx");
            require(vy, "vy");
            if (sim->impl->dimension() == 3) {
                require(z, "z");
                require(vz, "vz");
            }
        });
        if (count == 0 && !sim->impl->distributed()) return;  // collective: every rank takes part
        const double* position[] = {x, y, z};
        const double* velocity[] = {vx, vy, vz};
        sim->impl->add_particles(count, position, velocity, weight);
    });
}

lpm_status lpm_sim_add_parcels(lpm_sim* sim, size_t count, const double* x, const double* y,
                               const double* z, const double* vx, const double* vy, const double* vz,
                               const double* weight) {
    return add_parcels("lpm_sim_add_parcels", sim, count, x, y, z, vx, vy, vz, weight);
}

lpm_status lpm_sim_add_particles(lpm_sim* sim, size_t count, const double* x, const double* y,
                                 const double* z, const double* vx, const double* vy,
                                 const double* vz) {
    return add_parcels("lpm_sim_add_particles", sim, count, x, y, z, vx, vy, vz, nullptr);
}

lpm_status lpm_sim_set_fluid_velocity(lpm_sim* sim, size_t ncells, const double* ux,
                                      const double* uy, const double* uz) {
    return guarded("lpm_sim_set_fluid_velocity", [&] {
        require(sim, "sim");
        require(ux, "ux");
        require(uy, "uy");
        const int dimension = sim->impl->dimension();
        if (dimension == 2 && uz) lpm::fail(lpm::Errc::invalid_value, "uz must be NULL on a 2-D lattice");
        if (dimension == 3) require(uz, "uz");
        require_cells(sim, ncells);
        // check every component before changing any, so a bad uy leaves ux as it was
        const long cells = sim->impl->cell_count();
        const double* components[] = {ux, uy, uz};
        const char* names[] = {"ux", "uy", "uz"};
        for (int a = 0; a < dimension; ++a)
            for (long c = 0; c < cells; ++c)
                if (!std::isfinite(components[a][c]))
                    lpm::fail(lpm::Errc::invalid_value, "fluid velocity ", names[a], "[", c, "] = ", components[a][c],
                              " is not finite");
        const char* fields[] = {"fluid_velocity_x", "fluid_velocity_y", "fluid_velocity_z"};
        for (int a = 0; a < dimension; ++a) sim->impl->set_field(fields[a], components[a]);
    });
}

lpm_status lpm_sim_set_field(lpm_sim* sim, const char* field, size_t ncells, const double* values) {
    return guarded("lpm_sim_set_field", [&] {
        require(sim, "sim");
        auto checks = [&] {
            require(field, "field");
            require(values, "values");
            require_cells(sim, ncells);
        };
        // `solid` is collective; the fluid velocity is each rank's own
        if (field && std::strcmp(field, "solid") == 0) checked_everywhere(sim, checks);
        else checks();
        sim->impl->set_field(field, values);
    });
}

lpm_status lpm_sim_step(lpm_sim* sim, int nsteps) {
    return guarded("lpm_sim_step", [&] {
        require(sim, "sim");
        sim->impl->step(nsteps);
    });
}

lpm_status lpm_sim_get_field(const lpm_sim* sim, const char* field, size_t ncells, double* out) {
    return guarded("lpm_sim_get_field", [&] {
        require(sim, "sim");
        require(field, "field");
        require(out, "out");
        require_cells(sim, ncells);
        sim->impl->get_field(field, out);
    });
}

lpm_status lpm_sim_get_real(const lpm_sim* sim, const char* name, double* value) {
    return guarded("lpm_sim_get_real", [&] {
        require(sim, "sim");
        require(name, "name");
        require(value, "value");
        *value = sim->impl->get_real(name);
    });
}

lpm_status lpm_sim_get_box(const lpm_sim* sim, long lo[3], long hi[3]) {
    return guarded("lpm_sim_get_box", [&] {
        require(sim, "sim");
        require(lo, "lo");
        require(hi, "hi");
        sim->impl->box(lo, hi);
    });
}

lpm_status lpm_sim_save(const lpm_sim* sim, void* buffer, size_t capacity, size_t* size) {
    return guarded("lpm_sim_save", [&] {
        require(sim, "sim");
        checked_everywhere(sim, [&] { require(size, "size"); });
        const std::vector<std::uint8_t> bytes = sim->impl->save();  // distributed: on rank 0 only
        checked_everywhere(sim, [&] {
            if (buffer && capacity < bytes.size())
                lpm::fail(lpm::Errc::size_mismatch, "buffer of ", capacity,
                          " bytes is too small: the checkpoint needs ", bytes.size(), " (ask with buffer = NULL)");
        });
        if (buffer && !bytes.empty()) std::memcpy(buffer, bytes.data(), bytes.size());
        *size = bytes.size();
    });
}

lpm_status lpm_sim_load(const void* buffer, size_t size, lpm_sim** sim) {
    return guarded("lpm_sim_load", [&] {
        require(buffer, "buffer");
        require(sim, "sim (output pointer)");
        auto loaded = std::make_unique<lpm_sim>();
        loaded->impl = lpm::load_checkpoint(buffer, size);
        *sim = loaded.release();
    });
}

lpm_status lpm_sim_save_file(const lpm_sim* sim, const char* path) {
    return guarded("lpm_sim_save_file", [&] {
        require(sim, "sim");
        checked_everywhere(sim, [&] { require(path, "path"); });
        const std::vector<std::uint8_t> bytes = sim->impl->save();
        // one file, written by rank 0
        checked_everywhere(sim, [&] {
            if (!sim->impl->distributed() || sim->impl->rank() == 0) lpm::write_file_atomically(path, bytes);
        });
    });
}

lpm_status lpm_sim_load_file(const char* path, lpm_sim** sim) {
    return guarded("lpm_sim_load_file", [&] {
        require(path, "path");
        require(sim, "sim (output pointer)");
        const std::vector<std::uint8_t> bytes = lpm::read_file(path);
        auto loaded = std::make_unique<lpm_sim>();
        loaded->impl = lpm::load_checkpoint(bytes.data(), bytes.size());
        *sim = loaded.release();
    });
}

}  // extern "C"
