/* The C side of module lpm_mpi (bindings/fortran/lpm_mpi.f90): lpm_sim_load_mpi() and
 * lpm_sim_load_file_mpi() take a C MPI_Comm, whose representation only C knows (a pointer in
 * Open MPI, an int in MPICH), so Fortran passes its handle here and MPI_Comm_f2c converts it.
 * lpm_sim_create_mpi_f() needs no such help. Hidden: only the module calls these. */
#include <stddef.h>

#include "lpm/lpm_mpi.h"

#define LPM_FORTRAN_SHIM __attribute__((visibility("hidden")))

LPM_FORTRAN_SHIM lpm_status lpm_fortran_sim_load_mpi(const void *buffer, size_t size, MPI_Fint comm,
                                                     const long lo[3], const long hi[3], lpm_sim **sim);
LPM_FORTRAN_SHIM lpm_status lpm_fortran_sim_load_file_mpi(const char *path, MPI_Fint comm, const long lo[3],
                                                          const long hi[3], lpm_sim **sim);

/* other ranks than 0 pass no bytes (a zero-size Fortran array): NULL, as the C call asks */
lpm_status lpm_fortran_sim_load_mpi(const void *buffer, size_t size, MPI_Fint comm, const long lo[3],
                                    const long hi[3], lpm_sim **sim) {
    return lpm_sim_load_mpi(size > 0 ? buffer : NULL, size, MPI_Comm_f2c(comm), lo, hi, sim);
}

lpm_status lpm_fortran_sim_load_file_mpi(const char *path, MPI_Fint comm, const long lo[3], const long hi[3],
                                         lpm_sim **sim) {
    return lpm_sim_load_file_mpi(path, MPI_Comm_f2c(comm), lo, hi, sim);
}
