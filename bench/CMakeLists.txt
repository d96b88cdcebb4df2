# Studies and benchmarks: programs that measure and write docs/, never run as timed tests.
add_library(haff_gas STATIC haff_gas.c)
target_include_directories(haff_gas PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(haff_gas PUBLIC lpm m PRIVATE lpm_warnings)
add_executable(haff_cooling haff_cooling.c rough_spheres.c)
target_link_libraries(haff_cooling PRIVATE haff_gas program_options lpm_warnings)

add_library(tracker STATIC tracker.c)
target_include_directories(tracker PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(tracker PUBLIC m PRIVATE lpm_warnings)
add_executable(step_benchmark step_benchmark.c)
target_link_libraries(step_benchmark PRIVATE lpm hindered_experiment tracker program_options lpm_warnings)
add_executable(accuracy_cost accuracy_cost.c accuracy_cost_3d.c)
target_link_libraries(accuracy_cost PRIVATE lpm tracker program_options lpm_warnings)

# The scaling study behind docs/scaling.md (mpirun -np 2): it defines the MPI functions that
# liblpm_mpi calls and forwards them to PMPI_* to count them, so it exports its symbols.
if(LPM_HAVE_MPI)
  add_executable(mpi_scaling mpi_scaling.c)
  target_link_libraries(mpi_scaling PRIVATE lpm_mpi program_options m lpm_warnings)
  set_target_properties(mpi_scaling PROPERTIES ENABLE_EXPORTS ON)
endif()
