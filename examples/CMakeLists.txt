add_executable(settling_cloud settling_cloud.c)
target_link_libraries(settling_cloud PRIVATE lpm m lpm_warnings)
