find_package(PkgConfig REQUIRED)
pkg_check_modules(CMOCKA REQUIRED IMPORTED_TARGET cmocka)

# C API tests: CMocka, linked against the shared library exactly as a host would.
set(LPM_API_TESTS
  translation
  settling
  recombination
  conservation
  misuse
  checkpoint
  boundaries
  collisions)
foreach(name ${LPM_API_TESTS})
  add_executable(test_${name} test_${name}.c)
  target_link_libraries(test_${name} PRIVATE lpm PkgConfig::CMOCKA m lpm_warnings)
  add_test(NAME ${name} COMMAND test_${name})
endforeach()

# The public header compiles alone, as strict C99 and as C++.
add_test(NAME header_c99
  COMMAND ${CMAKE_C_COMPILER} -std=c99 -Wall -Wextra -pedantic -Werror -Wstrict-prototypes
          -fsyntax-only -I${PROJECT_SOURCE_DIR}/include ${CMAKE_CURRENT_SOURCE_DIR}/header_alone.c)
add_test(NAME header_cxx
  COMMAND ${CMAKE_CXX_COMPILER} -std=c++11 -Wall -Wextra -pedantic -Werror -fsyntax-only
          -x c++ -I${PROJECT_SOURCE_DIR}/include ${CMAKE_CURRENT_SOURCE_DIR}/header_alone.c)

# Unit tests of the internals (C++, CMocka), built from the library's own objects.
add_executable(unit_core unit_core.cpp)
target_link_libraries(unit_core PRIVATE lpm_objects PkgConfig::CMOCKA lpm_warnings)
add_test(NAME unit_core COMMAND unit_core)

# The installed library: header, shared (SONAME, only lpm_* exported) and static libraries,
# pkg-config file and CMake package, used by an out-of-tree host. Skipped under sanitizers (the
# consumer would need the sanitizer runtime too).
if(NOT LPM_SANITIZE)
  add_test(NAME install_consumer
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install_consumer.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR}
            ${CMAKE_C_COMPILER})
endif()

add_executable(unit_collisions unit_collisions.cpp)
target_link_libraries(unit_collisions PRIVATE lpm_objects PkgConfig::CMOCKA lpm_warnings)
add_test(NAME unit_collisions COMMAND unit_collisions)

# The reference scenes of the collision issue (needs the example and study code they share).
if(LPM_BUILD_EXAMPLES)
  add_executable(test_reference_scenes test_reference_scenes.c)
  target_link_libraries(test_reference_scenes PRIVATE hindered_experiment haff_gas PkgConfig::CMOCKA m lpm_warnings)
  add_test(NAME reference_scenes COMMAND test_reference_scenes)
endif()
