/* lumped over MPI: one simulation per rank, each holding its box of one global lattice.
 *
 * Link `lpm-mpi` (pkg-config) or `lpm::lpm_mpi` (CMake); it brings liblpm. Every lpm_sim_*
 * function of lpm/lpm.h works on the simulation these calls make, with these meanings: `ncells`
 * and every field array are the rank's own box (x fastest within the box);
 * lpm_sim_add_particles()/lpm_sim_add_parcels() are collective and each rank may pass any
 * particles of the global lattice (count 0 with NULL arrays allowed): the result is that of the
 * serial call on all ranks' arrays concatenated in rank order; lpm_sim_step(), lpm_sim_get_real(),
 * lpm_sim_save(), lpm_sim_save_file(), lpm_sim_set_field() of "solid" and lpm_sim_destroy() are
 * collective; lpm_sim_get_field(), lpm_sim_set_fluid_velocity() and the fluid-velocity fields
 * are local. Totals (particles, energies, momenta, work, time, steps) are global and
 * bit-identical to the serial library's run of the same scene, for any rank count and tiling.
 * A collective call that fails fails on every rank with the same status and message and
 * changes nothing anywhere. docs/mpi.md has the details. */
#ifndef LPM_LPM_MPI_H
#define LPM_LPM_MPI_H

#include <mpi.h>

#include "lpm/lpm.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Creates this rank's part of a distributed simulation. Collective over `comm` (which the
 *  library duplicates). This rank holds cells lo[a] <= index < hi[a] on each axis (in 2-D the
 *  third entries are 0 and 1); the boxes of all ranks must tile the lattice exactly, and a box
 *  may be empty. lo = hi = NULL on every rank asks for a balanced tiling (read it back with
 *  lpm_sim_get_box()).
 *  @param scene the scene (the same on every rank)
 *  @param comm  the communicator
 *  @param lo    this rank's first cell on each axis (3 entries), or NULL
 *  @param hi    one past this rank's last cell on each axis (3 entries), or NULL
 *  @param[out] sim receives the simulation, only on success
 *  @return #LPM_OK; #LPM_ERROR_NULL_ARGUMENT, #LPM_ERROR_INVALID_VALUE (a tiling with a gap or
 *  an overlap, a box outside the lattice), the errors of lpm_sim_create(); the same on every rank */
LPM_API lpm_status lpm_sim_create_mpi(const lpm_scene *scene, MPI_Comm comm, const long lo[3],
                                      const long hi[3], lpm_sim **sim);

/** lpm_sim_create_mpi() for a Fortran integer communicator handle (`MPI_Comm_c2f`).
 *  @param scene the scene
 *  @param comm  the Fortran handle of the communicator
 *  @param lo    as for lpm_sim_create_mpi()
 *  @param hi    as for lpm_sim_create_mpi()
 *  @param[out] sim receives the simulation, only on success
 *  @return as lpm_sim_create_mpi() */
LPM_API lpm_status lpm_sim_create_mpi_f(const lpm_scene *scene, MPI_Fint comm, const long lo[3],
                                        const long hi[3], lpm_sim **sim);

/** Restarts a checkpoint (written by any number of ranks, or by the serial library) on this
 *  communicator and tiling. Collective; the bytes are read from rank 0's buffer.
 *  @param buffer the checkpoint (rank 0; other ranks pass NULL)
 *  @param size   its length in bytes (rank 0; other ranks 0)
 *  @param comm   the communicator
 *  @param lo     as for lpm_sim_create_mpi()
 *  @param hi     as for lpm_sim_create_mpi()
 *  @param[out] sim receives the simulation, only on success
 *  @return as lpm_sim_load() and lpm_sim_create_mpi() */
LPM_API lpm_status lpm_sim_load_mpi(const void *buffer, size_t size, MPI_Comm comm, const long lo[3],
                                    const long hi[3], lpm_sim **sim);

/** lpm_sim_load_mpi() from a file that rank 0 reads.
 *  @param path the file (read on rank 0)
 *  @param comm the communicator
 *  @param lo   as for lpm_sim_create_mpi()
 *  @param hi   as for lpm_sim_create_mpi()
 *  @param[out] sim receives the simulation, only on success
 *  @return as lpm_sim_load_mpi(); #LPM_ERROR_IO when the file cannot be read */
LPM_API lpm_status lpm_sim_load_file_mpi(const char *path, MPI_Comm comm, const long lo[3],
                                         const long hi[3], lpm_sim **sim);

#ifdef __cplusplus
}
#endif

#endif /* LPM_LPM_MPI_H */
