# Studies and benchmarks: programs that measure and write docs/, never run as timed tests.
add_library(haff_gas STATIC haff_gas.c)
target_include_directories(haff_gas PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(haff_gas PUBLIC lpm m PRIVATE lpm_warnings)
add_executable(haff_cooling haff_cooling.c)
target_link_libraries(haff_cooling PRIVATE haff_gas lpm_warnings)
