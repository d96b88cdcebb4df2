// The steady-state step allocates nothing: every global operator new of this program is counted,
// and after a few warm-up steps (the scratch grows to its size) further steps of a lattice whose
// occupancy no longer grows must not call it, one thread or several, every stage on or off.
// Built from the library's own objects, so the library's allocations are this program's.
#include <lpm/lpm.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <new>
#include <string>
#include <vector>

#include <csetjmp>
#include <cstdarg>
#include <cstddef>
#include <cstdint>
extern "C" {
#include <cmocka.h>  // Debian's cmocka 1.1 header has no extern "C" of its own
}

static std::atomic<long> allocations{0};
static std::atomic<bool> counting{false};
static const bool trap = std::getenv("LPM_TRAP_ALLOCATION") != nullptr;  // abort: a debugger shows where

void* operator new(std::size_t size) {
    allocations.fetch_add(1, std::memory_order_relaxed);
    if (trap && counting.load()) std::abort();
    if (void* p = std::malloc(size ? size : 1)) return p;
    throw std::bad_alloc();
}
void* operator new[](std::size_t size) { return operator new(size); }
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
    allocations.fetch_add(1, std::memory_order_relaxed);
    if (trap && counting.load()) std::abort();
    return std::malloc(size ? size : 1);
}
void* operator new[](std::size_t size, const std::nothrow_t& tag) noexcept { return operator new(size, tag); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

#define CHECK(call)                                                                                \
    do {                                                                                           \
        const lpm_status s_ = (call);                                                              \
        if (s_ != LPM_OK) fail_msg("%s: %s", #call, lpm_last_error());                            \
    } while (0)

struct Setting {
    const char* name;
    const char* values;  // "key=value;key=value"
};

// Every cell holds two parcels moving apart, on a periodic lattice (occupancy stays full): 48 x 48
// in 2-D, 16 x 16 x 12 in 3-D.
static lpm_sim* make(const Setting& setting, int threads, int dim) {
    lpm_scene* scene = nullptr;
    CHECK(lpm_scene_create(&scene));
    const int n = dim == 3 ? 16 : 48, layers = dim == 3 ? 12 : 1;
    CHECK(lpm_scene_set_real(scene, "lattice.nx", n));
    CHECK(lpm_scene_set_real(scene, "lattice.ny", n));
    CHECK(lpm_scene_set_real(scene, "lattice.dx", 0.01));
    CHECK(lpm_scene_set_real(scene, "lattice.dy", 0.01));
    if (dim == 3) {
        CHECK(lpm_scene_set_real(scene, "lattice.nz", layers));
        CHECK(lpm_scene_set_real(scene, "lattice.dz", 0.01));
        CHECK(lpm_scene_set(scene, "boundary.zlo", "periodic"));
        CHECK(lpm_scene_set(scene, "boundary.zhi", "periodic"));
    }
    CHECK(lpm_scene_set_real(scene, "time.dt", 0.01));
    CHECK(lpm_scene_set_real(scene, "particle.diameter", 1e-3));
    CHECK(lpm_scene_set_real(scene, "particle.density", 2500));
    CHECK(lpm_scene_set_real(scene, "threads", threads));
    for (const char* side : {"boundary.xlo", "boundary.xhi", "boundary.ylo", "boundary.yhi"})
        CHECK(lpm_scene_set(scene, side, "periodic"));
    std::string text = setting.values;
    for (std::size_t begin = 0; begin < text.size();) {
        std::size_t end = text.find(';', begin);
        if (end == std::string::npos) end = text.size();
        const std::string pair = text.substr(begin, end - begin);
        const std::size_t equals = pair.find('=');
        CHECK(lpm_scene_set(scene, pair.substr(0, equals).c_str(), pair.substr(equals + 1).c_str()));
        begin = end + 1;
    }
    lpm_sim* sim = nullptr;
    CHECK(lpm_sim_create(scene, &sim));
    lpm_scene_destroy(scene);
    std::vector<double> x, y, z, vx, vy, vz;
    for (int c = 0; c < n * n * layers; ++c)
        for (int k = 0; k < 2; ++k) {
            x.push_back((c % n + 0.3 + 0.4 * k) * 0.01);
            y.push_back((c / n % n + 0.5) * 0.01);
            z.push_back((c / (n * n) + 0.5) * 0.01);
            vx.push_back(k ? 0.25 : 0.35);
            vy.push_back(k ? -0.1 : 0.1);
            vz.push_back(k ? 0.05 : -0.15);
        }
    if (dim == 3)
        CHECK(lpm_sim_add_particles(sim, x.size(), x.data(), y.data(), z.data(), vx.data(), vy.data(), vz.data()));
    else
        CHECK(lpm_sim_add_particles(sim, x.size(), x.data(), y.data(), nullptr, vx.data(), vy.data(), nullptr));
    return sim;
}

static void test_no_allocation_in_steady_state(void**) {
    const Setting settings[] = {
        {"advection", ""},
        {"drag and gravity", "drag=stokes;gravity=on;gravity.y=-0.5"},
        {"schiller-naumann, quasi basis, verlet", "drag=schiller-naumann;drag.basis=quasi;integrator=verlet"},
        {"paper collisions", "drag=stokes;collisions=on"},
        {"kinetic collisions", "collisions=on;collision.model=kinetic"},
        {"conservative dispersion", "dispersion=conservative;drag=stokes"},
        {"diffusion", "diffusion=on;diffusion.coefficient=0.002"},
        {"packing, hindered closure", "drag=hindered;gravity=on;packing=on"},
    };
    for (int dim : {2, 3})
        for (const Setting& setting : settings)
            for (int threads : {1, 2, 3}) {
                lpm_sim* sim = make(setting, threads, dim);
                // warm-up: each of the three state buffers (the third holds the start of a multi-step
                // call) is written once, and the scratch reaches its size
                CHECK(lpm_sim_step(sim, 4));
                CHECK(lpm_sim_step(sim, 1));
                CHECK(lpm_sim_step(sim, 4));
                // and the pieces filed between blocks reach their steady count (in 3-D the lumps take
                // some 20 steps to spread into their neighbours along z, 256 cells away)
                CHECK(lpm_sim_step(sim, 20));
                const long before = allocations.load();
                counting = true;
                CHECK(lpm_sim_step(sim, 1));
                CHECK(lpm_sim_step(sim, 3));
                counting = false;
                const long made = allocations.load() - before;
                if (made != 0)
                    fail_msg("%s, %d-D, %d threads: %ld allocations in 4 steady steps", setting.name, dim, threads, made);
                lpm_sim_destroy(sim);
            }
}

int main() {
    const struct CMUnitTest tests[] = {cmocka_unit_test(test_no_allocation_in_steady_state)};
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
