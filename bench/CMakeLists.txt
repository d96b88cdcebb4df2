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
