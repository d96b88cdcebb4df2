# How every example and study program reads its command line (--help, usage errors: exit 2).
add_library(program_options STATIC common/options.c)
target_include_directories(program_options PUBLIC common)
target_link_libraries(program_options PUBLIC lpm PRIVATE lpm_warnings)
# VTK ImageData files of cell fields, for ParaView.
add_library(vti_writer STATIC common/vti.c)
target_include_directories(vti_writer PUBLIC common)
target_link_libraries(vti_writer PRIVATE lpm_warnings)

add_executable(settling_cloud settling_cloud.c)
target_link_libraries(settling_cloud PRIVATE lpm program_options m lpm_warnings)

# The paper's hindered-settling experiment; its core is shared with the tests.
add_library(hindered_experiment STATIC hindered/experiment.c)
target_include_directories(hindered_experiment PUBLIC hindered)
target_link_libraries(hindered_experiment PUBLIC lpm m PRIVATE lpm_warnings)
add_executable(hindered_settling hindered/hindered_settling.c)
target_link_libraries(hindered_settling PRIVATE hindered_experiment program_options lpm_warnings)

add_executable(rotating_flow rotating_flow.c)
target_link_libraries(rotating_flow PRIVATE lpm program_options m lpm_warnings)
if(LPM_HAVE_FORTRAN)
  # what the Fortran hosts share: their command line, stopping on a failed call
  add_library(example_host_f STATIC fortran/example_host.f90)
  target_link_libraries(example_host_f PUBLIC lpm_fortran)
  add_executable(rotating_flow_f fortran/rotating_flow.f90)
  target_link_libraries(rotating_flow_f PRIVATE example_host_f)
endif()

add_executable(minimal minimal.c)
target_link_libraries(minimal PRIVATE lpm program_options lpm_warnings)
add_executable(coupling_vtk coupling_vtk.c)
target_link_libraries(coupling_vtk PRIVATE lpm program_options vti_writer m lpm_warnings)

# Dense beds with packing = on (docs/dense-beds.md): a settling column and a fluidised bed.
add_executable(dense_beds dense_beds/dense_beds.c)
target_link_libraries(dense_beds PRIVATE lpm program_options m lpm_warnings)

# A 3-D host: particles settling through an ABC flow (VTK files, a slice picture); its Fortran
# and Python counterparts run the same scene.
add_executable(settling_3d settling_3d.c)
target_link_libraries(settling_3d PRIVATE lpm program_options vti_writer m lpm_warnings)
if(LPM_HAVE_FORTRAN)
  add_executable(settling_3d_f fortran/settling_3d.f90)
  target_link_libraries(settling_3d_f PRIVATE example_host_f)
endif()

# MPI hosts (liblpm_mpi): examples/mpi
if(LPM_HAVE_MPI)
  add_subdirectory(mpi)
endif()
