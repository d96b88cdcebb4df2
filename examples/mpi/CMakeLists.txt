# MPI hosts with their own decomposition (docs/mpi.md), each checked against the serial library by
# ctest under mpirun -np 4 (tests/CMakeLists.txt): a Fortran one in 2-D (its ranks a 2-D grid,
# MPI_Cart_create and module lpm_mpi's type(MPI_Comm)), a C one in 3-D (the balanced tiling).
add_executable(settling_3d_mpi settling_3d_mpi.c)
target_link_libraries(settling_3d_mpi PRIVATE lpm_mpi m lpm_warnings)
if(TARGET lpm_mpi_fortran AND LPM_HAVE_MPI_F08)
  add_executable(cellular_cloud_mpi_f cellular_cloud.f90)
  target_link_libraries(cellular_cloud_mpi_f PRIVATE lpm_mpi_fortran MPI::MPI_Fortran)
  target_compile_options(cellular_cloud_mpi_f PRIVATE
    $<$<COMPILE_LANG_AND_ID:Fortran,GNU>:-std=f2008 -Wall -Wextra -pedantic>
    $<$<AND:$<COMPILE_LANG_AND_ID:Fortran,GNU>,$<BOOL:${LPM_WARNINGS_AS_ERRORS}>>:-Werror>)
endif()
