// The versioned hook through which liblpm_mpi (src/mpi/) makes a simulation of one box of a
// distributed lattice: it passes its Communicator (engine/communicator.hpp, which it owns no
// more after the call) and the interface version it was built with. Exported from liblpm (its
// name starts with lpm_) but not declared in any public header: only liblpm_mpi calls it.
#pragma once

#include "lpm/lpm.h"

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

// How lpm_internal_distributed_sim starts the simulation.
enum { LPM_INTERNAL_FROM_SCENE = 0, LPM_INTERNAL_FROM_BUFFER = 1, LPM_INTERNAL_FROM_FILE = 2 };

// Collective over the communicator: a new simulation of `scene`, or a checkpoint read on rank 0
// from `buffer`/`size` or from the file `path`. lo = hi = NULL on every rank: a balanced tiling.
// `function` names the public call in error messages. Argument errors on any rank are agreed.
LPM_API lpm_status lpm_internal_distributed_sim(int version, const char* function, void* communicator, int from,
                                                const lpm_scene* scene, const void* buffer, size_t size,
                                                const char* path, const long* lo, const long* hi, lpm_sim** sim);

#ifdef __cplusplus
}
#endif
