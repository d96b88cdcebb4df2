// The hook through which liblpm_mpi makes a simulation of one box of a distributed lattice
// (api/distributed_hook.hpp).
#include "api/distributed_hook.hpp"

#include "api/guarded.hpp"
#include "engine/communicator.hpp"
#include "engine/distributed_transport.hpp"
#include "io/checkpoint_format.hpp"

#include <memory>
#include <vector>

using lpm::api::guarded;
using lpm::api::require;

extern "C" {

// The MPI library's way in (api/distributed_hook.hpp): not part of the public interface.
lpm_status lpm_internal_distributed_sim(int version, const char* function, void* communicator, int from,
                                        const lpm_scene* scene, const void* buffer, size_t size, const char* path,
                                        const long* lo, const long* hi, lpm_sim** sim) {
    return guarded(function ? function : "lpm_sim_create_mpi", [&] {
        // taken at once, so that any failure frees it (on every rank: failures here are agreed)
        std::shared_ptr<lpm::Communicator> shared(static_cast<lpm::Communicator*>(communicator));
        if (version != lpm::Communicator::kVersion)
            lpm::fail(lpm::Errc::internal, "liblpm_mpi (interface ", version, ") does not match liblpm (interface ",
                      lpm::Communicator::kVersion, "): install both from the same version");
        require(shared.get(), "communicator");
        std::vector<std::uint8_t> bytes;
        std::unique_ptr<lpm::Error> local;
        try {
            require(sim, "sim (output pointer)");
            if (from == LPM_INTERNAL_FROM_SCENE) {
                require(scene, "scene");
            } else if (shared->rank() == 0) {  // a checkpoint: rank 0 reads it
                if (from == LPM_INTERNAL_FROM_FILE) {
                    require(path, "path (on rank 0)");
                    bytes = lpm::read_file(path);
                } else {
                    require(buffer, "buffer (on rank 0)");
                    bytes.assign(static_cast<const std::uint8_t*>(buffer), static_cast<const std::uint8_t*>(buffer) + size);
                }
            }
        } catch (...) {
            local = lpm::current_failure();
        }
        if (auto agreed = lpm::agree_over(*shared, local.get(), 0)) throw lpm::Error(*agreed);
        auto created = std::make_unique<lpm_sim>();
        const bool fresh = from == LPM_INTERNAL_FROM_SCENE;
        created->impl = lpm::make_distributed(fresh ? &scene->scene : nullptr, fresh ? nullptr : &bytes, shared, lo, hi);
        *sim = created.release();
    });
}

}  // extern "C"
