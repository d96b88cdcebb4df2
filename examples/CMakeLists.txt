add_executable(settling_cloud settling_cloud.c)
target_link_libraries(settling_cloud PRIVATE lpm m lpm_warnings)

# The paper's hindered-settling experiment; its core is shared with the tests.
add_library(hindered_experiment STATIC hindered/experiment.c)
target_include_directories(hindered_experiment PUBLIC hindered)
target_link_libraries(hindered_experiment PUBLIC lpm m PRIVATE lpm_warnings)
add_executable(hindered_settling hindered/hindered_settling.c)
target_link_libraries(hindered_settling PRIVATE hindered_experiment lpm_warnings)
