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
  collisions
  threads
  hard_cases
  accuracy
  same_bits)
foreach(name ${LPM_API_TESTS})
  add_executable(test_${name} test_${name}.c)
  target_link_libraries(test_${name} PRIVATE lpm PkgConfig::CMOCKA m Threads::Threads lpm_warnings)
  add_test(NAME ${name} COMMAND test_${name})
endforeach()

# The public header compiles alone, as strict C99 and as C++.
add_test(NAME header_c99
  COMMAND ${CMAKE_C_COMPILER} -std=c99 -Wall -Wextra -pedantic -Werror -Wstrict-prototypes
          -fsyntax-only -I${PROJECT_SOURCE_DIR}/include ${CMAKE_CURRENT_SOURCE_DIR}/header_alone.c)
add_test(NAME header_cxx
  COMMAND ${CMAKE_CXX_COMPILER} -std=c++11 -Wall -Wextra -pedantic -Werror -fsyntax-only
          -x c++ -I${PROJECT_SOURCE_DIR}/include ${CMAKE_CURRENT_SOURCE_DIR}/header_alone.c)

# The source layout's dependency rules (docs/architecture.md): the tree keeps them, and every kind
# of breach planted in a copy of it is caught.
if(Python3_Interpreter_FOUND)
  add_test(NAME layout_rules COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_layout.py --self-test)
  # docs/architecture.md's picture is drawn from the same rules (and, with Graphviz, is current)
  find_program(LPM_DOT dot)
  set(picture ${PROJECT_SOURCE_DIR}/docs/architecture.dot)
  if(LPM_DOT)
    list(APPEND picture ${PROJECT_SOURCE_DIR}/docs/img/architecture.svg ${LPM_DOT})
  endif()
  add_test(NAME layout_picture COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_layout.py --dot-current ${picture})
endif()

# Unit tests of the internals (C++, CMocka), built from the library's own objects.
add_executable(unit_core unit_core.cpp)
target_link_libraries(unit_core PRIVATE lpm_objects PkgConfig::CMOCKA lpm_warnings)
add_test(NAME unit_core COMMAND unit_core)
add_executable(unit_steady_state unit_steady_state.cpp)
target_link_libraries(unit_steady_state PRIVATE lpm_objects PkgConfig::CMOCKA lpm_warnings)
add_test(NAME unit_steady_state COMMAND unit_steady_state)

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

# Python bindings: the standard unittest runner, against the library just built.
if(Python3_Interpreter_FOUND AND NOT LPM_SANITIZE)  # an ASan library cannot load into a plain python3
  add_test(NAME python_bindings
    COMMAND ${Python3_EXECUTABLE} -m unittest discover -v -s ${PROJECT_SOURCE_DIR}/bindings/python/tests)
  set_tests_properties(python_bindings PROPERTIES ENVIRONMENT
    "LPM_LIBRARY=$<TARGET_FILE:lpm>;PYTHONPATH=${PROJECT_SOURCE_DIR}/bindings/python;PYTHONDONTWRITEBYTECODE=1")
endif()

# The Fortran module's wrappers (scene_get, parcels, memory checkpoints).
if(TARGET lpm_fortran)
  add_executable(test_fortran test_fortran.f90)
  target_link_libraries(test_fortran PRIVATE lpm_fortran)
  target_compile_options(test_fortran PRIVATE $<$<COMPILE_LANG_AND_ID:Fortran,GNU>:-std=f2008 -Wall -Wextra -Wno-compare-reals>)
  add_test(NAME fortran_module COMMAND test_fortran)
endif()

# The same scene from C, Fortran and Python: identical fields.
if(LPM_BUILD_EXAMPLES AND Python3_Interpreter_FOUND AND NOT LPM_SANITIZE)
  if(LPM_HAVE_FORTRAN)
    set(fortran_host $<TARGET_FILE:rotating_flow_f>)
  else()
    set(fortran_host -)
  endif()
  add_test(NAME hosts_agree
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/compare_hosts.sh $<TARGET_FILE:rotating_flow> ${fortran_host}
            ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/examples/python/rotating_flow.py $<TARGET_FILE:lpm>
            ${PROJECT_SOURCE_DIR}/bindings/python)
  set_tests_properties(hosts_agree PROPERTIES ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1")
endif()

# The examples run as smoke tests.
if(LPM_BUILD_EXAMPLES)
  add_test(NAME example_minimal COMMAND minimal)
  add_test(NAME example_settling_cloud COMMAND settling_cloud --steps 300)
  add_test(NAME example_coupling_vtk COMMAND coupling_vtk --steps 60 --every 20 --out ${CMAKE_CURRENT_BINARY_DIR}/coupling-out)
  add_test(NAME example_hindered_settling COMMAND hindered_settling --realisations 3 --no-plot --out ${CMAKE_CURRENT_BINARY_DIR}/hindered-out)
endif()

# Every example and study program: --help (usage on stdout, exit 0), an unknown option (usage on
# stderr, exit 2), and neither writes a file. hindered_settling is not listed yet: it takes --help
# for an option that needs a value.
if(LPM_BUILD_EXAMPLES)
  set(programs $<TARGET_FILE:minimal> $<TARGET_FILE:settling_cloud> $<TARGET_FILE:coupling_vtk>
      $<TARGET_FILE:rotating_flow> $<TARGET_FILE:haff_cooling> $<TARGET_FILE:step_benchmark>
      $<TARGET_FILE:accuracy_cost> ${PROJECT_SOURCE_DIR}/bench/profile_step.sh)
  if(LPM_HAVE_FORTRAN)
    list(APPEND programs $<TARGET_FILE:rotating_flow_f>)
  endif()
  if(Python3_Interpreter_FOUND AND NOT LPM_SANITIZE)  # an ASan library cannot load into a plain python3
    list(APPEND programs ${PROJECT_SOURCE_DIR}/examples/python/rotating_flow.py
         ${PROJECT_SOURCE_DIR}/examples/python/reference_scene.py)
    set(python ${Python3_EXECUTABLE})
  else()
    set(python -)
  endif()
  add_test(NAME programs_behave COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/programs_behave.sh ${python} ${programs})
  set_tests_properties(programs_behave PROPERTIES ENVIRONMENT
    "LPM_LIBRARY=$<TARGET_FILE:lpm>;PYTHONPATH=${PROJECT_SOURCE_DIR}/bindings/python;PYTHONDONTWRITEBYTECODE=1")
endif()

# The ABI against the committed baseline (skipped without abigail-tools or debug info).
find_program(LPM_ABIDW abidw)
if(LPM_ABIDW AND NOT LPM_SANITIZE AND CMAKE_BUILD_TYPE STREQUAL "RelWithDebInfo")
  add_test(NAME abi_baseline COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/abi_check.sh $<TARGET_FILE:lpm> ${PROJECT_SOURCE_DIR})
endif()

# The Python notebook-style example reproduces the C experiment's n for the same seed.
if(Python3_Interpreter_FOUND AND NOT LPM_SANITIZE)
  add_test(NAME python_reference_scene
    COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/examples/python/reference_scene.py --seed 1 --realisations 1)
  set_tests_properties(python_reference_scene PROPERTIES
    ENVIRONMENT "LPM_LIBRARY=$<TARGET_FILE:lpm>;PYTHONPATH=${PROJECT_SOURCE_DIR}/bindings/python;PYTHONDONTWRITEBYTECODE=1"
    PASS_REGULAR_EXPRESSION "seed 1: n = 0.28332538522042161")
endif()

# The benchmark's smoke run (no timing is asserted anywhere).
if(LPM_BUILD_EXAMPLES)
  add_test(NAME benchmark_smoke COMMAND step_benchmark --smoke)
endif()
if(LPM_BUILD_EXAMPLES)
  add_test(NAME accuracy_study_smoke COMMAND accuracy_cost --smoke)
endif()
