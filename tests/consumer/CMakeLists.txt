cmake_minimum_required(VERSION 3.25)
project(lpm_consumer LANGUAGES C)
find_package(lpm 0.1 REQUIRED)
# No RPATH settings here: CMake's own build-tree RUNPATH (the imported libraries' directory) is
# what lets these run from a non-system prefix without LD_LIBRARY_PATH.
add_executable(consumer consumer.c)
target_link_libraries(consumer PRIVATE lpm::lpm)
# The static library: needs the C++ and OpenMP runtimes from the package, nothing from this file.
add_executable(consumer_static consumer.c)
target_link_libraries(consumer_static PRIVATE lpm::lpm_static)

option(LPM_CONSUMER_FORTRAN "Also build the Fortran host (lpm::lpm_fortran)" OFF)
if(LPM_CONSUMER_FORTRAN)
  enable_language(Fortran)
  add_executable(consumer_fortran consumer.f90)
  target_link_libraries(consumer_fortran PRIVATE lpm::lpm_fortran)
endif()
