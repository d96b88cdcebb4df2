cmake_minimum_required(VERSION 3.25)
project(lumped VERSION 0.1.0 DESCRIPTION "The lumped particle model for dense particle-laden flow"
        LANGUAGES C CXX)

option(LPM_BUILD_TESTS "Build the test suite" ${PROJECT_IS_TOP_LEVEL})
option(LPM_BUILD_EXAMPLES "Build the examples" ${PROJECT_IS_TOP_LEVEL})
option(LPM_WARNINGS_AS_ERRORS "Treat compiler warnings as errors" OFF)
set(LPM_SANITIZE "" CACHE STRING "Sanitizers for every target, e.g. address,undefined")
option(LPM_FUZZ "Build the libFuzzer targets (clang)" OFF)
option(LPM_CHECK_VOUCHED_ZEROS
       "Read every per-cell array freed as known zero, and abort on a nonzero byte (the tests' builds)" OFF)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_C_STANDARD 99)
set(CMAKE_C_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)
find_package(OpenMP COMPONENTS CXX)

# Warnings for our own targets only.
add_library(lpm_warnings INTERFACE)
target_compile_options(lpm_warnings INTERFACE
  $<$<COMPILE_LANG_AND_ID:CXX,GNU,Clang>:-Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion>
  $<$<COMPILE_LANG_AND_ID:C,GNU,Clang>:-Wall -Wextra -Wpedantic -Wstrict-prototypes>
  $<$<BOOL:${LPM_WARNINGS_AS_ERRORS}>:-Werror>)
if(LPM_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
if(LPM_SANITIZE)
  add_compile_options(-fsanitize=${LPM_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${LPM_SANITIZE})
  # Eigen's vectors start as NaN here, so a read of one never set shows up in the tests
  add_compile_definitions(EIGEN_INITIALIZE_MATRICES_BY_NAN)
endif()

# ---- the library ---------------------------------------------------------------------------
# The library in parts (docs/architecture.md): api/ -> io/ -> engine/ -> model/ -> scene/, base/.
set(LPM_SOURCES
  src/api/any_simulation.cpp
  src/api/capi.cpp
  src/api/distributed_hook.cpp
  src/api/status.cpp
  src/base/exact_sum.cpp
  src/base/kept_mappings.cpp
  src/base/names.cpp
  src/engine/distributed_transport.cpp
  src/engine/memory_bound.cpp
  src/engine/schedule.cpp
  src/engine/filed_pieces.cpp
  src/engine/simulation.cpp
  src/io/binning.cpp
  src/io/checkpoint_format.cpp
  src/io/checkpoint_state.cpp
  src/io/fields.cpp
  src/model/boundaries.cpp
  src/model/collision_batch.cpp
  src/model/kick_batch.cpp
  src/model/piece_sums.cpp
  src/model/recombination.cpp
  src/scene/config.cpp
  src/scene/parameters.cpp
  src/scene/scene.cpp)

# One set of objects for both libraries (and for the internal unit tests).
add_library(lpm_objects OBJECT ${LPM_SOURCES})
set_target_properties(lpm_objects PROPERTIES
  POSITION_INDEPENDENT_CODE ON
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)
target_include_directories(lpm_objects PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/src>)
target_compile_definitions(lpm_objects PRIVATE
  LPM_BUILDING_LIBRARY
  LPM_VERSION_STRING="${PROJECT_VERSION}"
  EIGEN_MPL2_ONLY)
# Scalar code for the 2- and 3-vectors: Eigen's packets for them are assembled element by element
# and read back whole, a store-forwarding stall per vector (measured, docs/performance-profile.md).
# PUBLIC: the internal unit tests must see the same types.
target_compile_definitions(lpm_objects PUBLIC EIGEN_DONT_VECTORIZE)
# Floating-point code as written: no multiply and add fused into one rounding, whatever -march a
# build adds (the same bits on every x86-64, and in a batch loop as in the one-cell code). The
# batch loops (model/recombination.cpp, kick_batch.cpp, collision_batch.cpp, piece_sums.cpp, io/binning.cpp)
# alone read neither errno from sqrt nor the exception flags: there sqrt is one instruction (no
# call behind a test) and a selection between two computed values a vector blend, so that they
# vectorise; neither changes a value.
target_compile_options(lpm_objects PRIVATE $<$<COMPILE_LANGUAGE:CXX>:-ffp-contract=off>)
set_source_files_properties(src/model/recombination.cpp src/model/kick_batch.cpp src/model/collision_batch.cpp
  src/model/piece_sums.cpp src/io/binning.cpp
  PROPERTIES COMPILE_OPTIONS "-fno-math-errno;-fno-trapping-math")
if(LPM_CHECK_VOUCHED_ZEROS)
  target_compile_definitions(lpm_objects PRIVATE LPM_CHECK_VOUCHED_ZEROS)
endif()
target_link_libraries(lpm_objects PUBLIC Eigen3::Eigen PRIVATE lpm_warnings)
if(OpenMP_CXX_FOUND)
  target_link_libraries(lpm_objects PUBLIC OpenMP::OpenMP_CXX)
endif()

set(LPM_EXPORT_MAP ${PROJECT_SOURCE_DIR}/src/api/lpm.map)
add_library(lpm SHARED $<TARGET_OBJECTS:lpm_objects>)
target_link_options(lpm PRIVATE "LINKER:--version-script=${LPM_EXPORT_MAP}")
if(NOT LPM_SANITIZE AND NOT LPM_FUZZ)  # clang's sanitizer runtimes come with the executable
  target_link_options(lpm PRIVATE "LINKER:--no-undefined")
endif()
set_target_properties(lpm PROPERTIES
  VERSION ${PROJECT_VERSION}
  SOVERSION ${PROJECT_VERSION_MAJOR}
  LINK_DEPENDS ${LPM_EXPORT_MAP})

add_library(lpm_static STATIC $<TARGET_OBJECTS:lpm_objects>)
set_target_properties(lpm_static PROPERTIES OUTPUT_NAME lpm)

foreach(target lpm lpm_static)
  target_include_directories(${target} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  # OpenMP::OpenMP_CXX only in the build tree: a static library's private dependencies go into its
  # exported interface, and an installed consumer (a C host, say) has no such target.
  target_link_libraries(${target} PRIVATE Threads::Threads
    $<$<BOOL:${OpenMP_CXX_FOUND}>:$<BUILD_INTERFACE:OpenMP::OpenMP_CXX>>)
endforeach()

# OpenMP's runtime as a static host must link it: plain names (-lgomp) where the compiler finds the
# library by itself (so a compiler upgrade does not break the installed files), else full paths.
# LPM_OPENMP_LINK for the CMake package, LPM_PC_OPENMP for pkg-config's Libs.private.
set(LPM_OPENMP_LINK "")
set(LPM_PC_OPENMP "")
if(OpenMP_CXX_FOUND)
  foreach(name IN LISTS OpenMP_CXX_LIB_NAMES)
    set(path "${OpenMP_${name}_LIBRARY}")
    get_filename_component(dir "${path}" DIRECTORY)
    if(dir IN_LIST CMAKE_CXX_IMPLICIT_LINK_DIRECTORIES)
      list(APPEND LPM_OPENMP_LINK ${name})
      string(APPEND LPM_PC_OPENMP " -l${name}")
    else()
      list(APPEND LPM_OPENMP_LINK "${path}")
      string(APPEND LPM_PC_OPENMP " -L${dir} -l${name}")
    endif()
  endforeach()
  if(NOT OpenMP_CXX_LIB_NAMES)  # a compiler whose flag alone brings the runtime
    separate_arguments(flags NATIVE_COMMAND "${OpenMP_CXX_FLAGS}")
    list(APPEND LPM_OPENMP_LINK ${flags})
    string(APPEND LPM_PC_OPENMP " ${OpenMP_CXX_FLAGS}")
  endif()
endif()
target_link_libraries(lpm_static INTERFACE m stdc++)
foreach(item IN LISTS LPM_OPENMP_LINK)
  target_link_libraries(lpm_static INTERFACE $<INSTALL_INTERFACE:${item}>)
endforeach()
add_library(lpm::lpm ALIAS lpm)
add_library(lpm::lpm_static ALIAS lpm_static)

# ---- the MPI library (when CMake finds MPI): liblpm_mpi, lpm/lpm_mpi.h, lpm-mpi ---------------
# MPI stays in this library (docs/mpi.md): it implements the engine's Communicator over MPI and
# reaches the engine through liblpm's versioned hook, so liblpm and lpm/lpm.h never need MPI.
find_package(MPI COMPONENTS C)
if(MPI_C_FOUND)
  set(LPM_MPI_EXPORT_MAP ${PROJECT_SOURCE_DIR}/src/mpi/lpm_mpi.map)
  add_library(lpm_mpi SHARED src/mpi/mpi_communicator.cpp)
  target_include_directories(lpm_mpi PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_compile_definitions(lpm_mpi PRIVATE OMPI_SKIP_MPICXX MPICH_SKIP_MPICXX)
  target_link_libraries(lpm_mpi PUBLIC lpm MPI::MPI_C PRIVATE lpm_warnings)
  target_link_options(lpm_mpi PRIVATE "LINKER:--version-script=${LPM_MPI_EXPORT_MAP}")
  set_target_properties(lpm_mpi PROPERTIES
    VERSION ${PROJECT_VERSION}
    SOVERSION ${PROJECT_VERSION_MAJOR}
    CXX_VISIBILITY_PRESET hidden
    LINK_DEPENDS ${LPM_MPI_EXPORT_MAP}
    INSTALL_RPATH "$ORIGIN")
  add_library(lpm::lpm_mpi ALIAS lpm_mpi)
  set(LPM_HAVE_MPI ON)
  message(STATUS "MPI found (${MPI_C_LIBRARIES}): building liblpm_mpi")
else()
  message(STATUS "MPI not found: liblpm_mpi is not built and its tests are skipped")
endif()

# ---- install: header, libraries, pkg-config, CMake package --------------------------------
install(FILES include/lpm/lpm.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/lpm)
if(LPM_HAVE_MPI)
  install(FILES include/lpm/lpm_mpi.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/lpm)
  install(TARGETS lpm_mpi EXPORT lpmMpiTargets LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(EXPORT lpmMpiTargets NAMESPACE lpm:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lpm)
endif()
install(TARGETS lpm lpm_static EXPORT lpmTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT lpmTargets NAMESPACE lpm:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lpm)
configure_package_config_file(cmake/lpmConfig.cmake.in ${PROJECT_BINARY_DIR}/lpmConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lpm)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/lpmConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES ${PROJECT_BINARY_DIR}/lpmConfig.cmake ${PROJECT_BINARY_DIR}/lpmConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lpm)
# pkg-config paths relative to the .pc file itself, so the installed tree can be moved (and
# `cmake --install --prefix` elsewhere works): prefix = pcfiledir/../.. for libdir "lib".
file(RELATIVE_PATH LPM_PC_TO_PREFIX "/root/${CMAKE_INSTALL_LIBDIR}/pkgconfig" "/root")
string(REGEX REPLACE "/$" "" LPM_PC_TO_PREFIX "${LPM_PC_TO_PREFIX}")
set(LPM_PC_PREFIX "\${pcfiledir}/${LPM_PC_TO_PREFIX}")
set(LPM_PC_LIBDIR "\${prefix}/${CMAKE_INSTALL_LIBDIR}")
set(LPM_PC_INCLUDEDIR "\${prefix}/${CMAKE_INSTALL_INCLUDEDIR}")
configure_file(cmake/lpm.pc.in ${PROJECT_BINARY_DIR}/lpm.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/lpm.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
if(LPM_HAVE_MPI)
  # MPI's own flags as CMake found them (an MPI host usually compiles with mpicc anyway)
  set(LPM_PC_MPI_CFLAGS "")
  foreach(dir IN LISTS MPI_C_INCLUDE_DIRS)
    string(APPEND LPM_PC_MPI_CFLAGS " -I${dir}")
  endforeach()
  set(LPM_PC_MPI_LIBS "")
  foreach(lib IN LISTS MPI_C_LIBRARIES)
    string(APPEND LPM_PC_MPI_LIBS " ${lib}")
  endforeach()
  configure_file(cmake/lpm-mpi.pc.in ${PROJECT_BINARY_DIR}/lpm-mpi.pc @ONLY)
  install(FILES ${PROJECT_BINARY_DIR}/lpm-mpi.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
endif()

# ---- Fortran module (when a Fortran compiler is found) --------------------------------------
include(CheckLanguage)
check_language(Fortran)
if(CMAKE_Fortran_COMPILER)
  enable_language(Fortran)
  add_library(lpm_fortran SHARED bindings/fortran/lpm.f90)
  # INSTALL_RPATH: the installed module library finds liblpm.so.0 beside itself ($ORIGIN, both go
  # to CMAKE_INSTALL_LIBDIR), so a host with only the prefix's lib in its own RUNPATH runs from any
  # prefix without LD_LIBRARY_PATH (RUNPATH is not inherited by a library's own dependencies).
  set_target_properties(lpm_fortran PROPERTIES
    VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}
    Fortran_MODULE_DIRECTORY ${PROJECT_BINARY_DIR}/fortran
    INSTALL_RPATH "$ORIGIN")
  target_compile_options(lpm_fortran PRIVATE
    $<$<COMPILE_LANG_AND_ID:Fortran,GNU>:-std=f2008 -Wall -Wextra -pedantic>
    $<$<AND:$<COMPILE_LANG_AND_ID:Fortran,GNU>,$<BOOL:${LPM_WARNINGS_AS_ERRORS}>>:-Werror>)
  target_include_directories(lpm_fortran PUBLIC
    $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/fortran>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/lpm/fortran>)
  target_link_libraries(lpm_fortran PUBLIC lpm)
  # threadprivate: each thread's lpm_last_error() rewrite (Fortran subscripts) is its own
  find_package(OpenMP COMPONENTS Fortran)
  if(OpenMP_Fortran_FOUND)
    target_link_libraries(lpm_fortran PRIVATE OpenMP::OpenMP_Fortran)
  endif()
  add_library(lpm::lpm_fortran ALIAS lpm_fortran)
  install(TARGETS lpm_fortran EXPORT lpmTargets LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(FILES ${PROJECT_BINARY_DIR}/fortran/lpm.mod DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/lpm/fortran)
  set(LPM_HAVE_FORTRAN ON)

  # Module lpm_mpi (liblpm_mpi_fortran), with MPI: its own library, so that module lpm and
  # liblpm_fortran stay free of MPI. Integer communicators need nothing of MPI's Fortran side;
  # the type(MPI_Comm) overloads are compiled in where MPI's mpi_f08 module works with this
  # compiler (FindMPI compiles a `use mpi_f08` to find out).
  if(LPM_HAVE_MPI)
    find_package(MPI COMPONENTS Fortran)
    add_library(lpm_mpi_fortran SHARED bindings/fortran/lpm_mpi.f90 bindings/fortran/lpm_mpi_shim.c)
    set_source_files_properties(bindings/fortran/lpm_mpi.f90 PROPERTIES Fortran_PREPROCESS ON)
    set_target_properties(lpm_mpi_fortran PROPERTIES
      VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}
      Fortran_MODULE_DIRECTORY ${PROJECT_BINARY_DIR}/fortran
      C_VISIBILITY_PRESET hidden
      INSTALL_RPATH "$ORIGIN")
    target_compile_options(lpm_mpi_fortran PRIVATE
      $<$<COMPILE_LANG_AND_ID:Fortran,GNU>:-std=f2008 -Wall -Wextra -pedantic>
      $<$<AND:$<COMPILE_LANG_AND_ID:Fortran,GNU>,$<BOOL:${LPM_WARNINGS_AS_ERRORS}>>:-Werror>)
    target_include_directories(lpm_mpi_fortran PUBLIC
      $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/fortran>
      $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/lpm/fortran>)
    target_link_libraries(lpm_mpi_fortran PUBLIC lpm_fortran lpm_mpi PRIVATE lpm_warnings)
    if(MPI_Fortran_FOUND AND MPI_Fortran_HAVE_F08_MODULE)
      target_compile_definitions(lpm_mpi_fortran PRIVATE LPM_HAVE_MPI_F08)
      target_link_libraries(lpm_mpi_fortran PRIVATE MPI::MPI_Fortran)
      set(LPM_HAVE_MPI_F08 ON)
      message(STATUS "MPI's mpi_f08 works with this compiler: module lpm_mpi takes type(MPI_Comm) too")
    else()
      message(STATUS "no usable mpi_f08: module lpm_mpi takes integer communicators only")
    endif()
    add_library(lpm::lpm_mpi_fortran ALIAS lpm_mpi_fortran)
    install(TARGETS lpm_mpi_fortran EXPORT lpmMpiTargets LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
    install(FILES ${PROJECT_BINARY_DIR}/fortran/lpm_mpi.mod DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/lpm/fortran)
    set(LPM_HAVE_MPI_FORTRAN ON)
  endif()
endif()

# ---- Python package (installed as plain files; ctypes finds the library) ------------------
set(LPM_PYTHON_DIR "${CMAKE_INSTALL_LIBDIR}/python3/dist-packages" CACHE STRING "Where the Python package goes")
install(DIRECTORY bindings/python/lpm DESTINATION ${LPM_PYTHON_DIR} FILES_MATCHING PATTERN "*.py")
# lpm/_install.py: where the installed package finds liblpm.so.0, written at install time (when
# `cmake --install --prefix` is known): relative to the package's own directory when both lie under
# the prefix (the tree can be moved), else absolute.
set(LPM_PYTHON_INSTALL_CODE [[
  set(lpm_python_dir "@LPM_PYTHON_DIR@")
  set(lpm_lib_dir "@CMAKE_INSTALL_LIBDIR@")
  foreach(dir lpm_python_dir lpm_lib_dir)
    if(NOT IS_ABSOLUTE "${${dir}}")
      set(${dir} "${CMAKE_INSTALL_PREFIX}/${${dir}}")
    endif()
  endforeach()
  if(NOT IS_ABSOLUTE "@LPM_PYTHON_DIR@" AND NOT IS_ABSOLUTE "@CMAKE_INSTALL_LIBDIR@")
    file(RELATIVE_PATH lpm_where "${lpm_python_dir}/lpm" "${lpm_lib_dir}")
    set(lpm_relative True)
  else()
    set(lpm_where "${lpm_lib_dir}")
    set(lpm_relative False)
  endif()
  set(lpm_file "$ENV{DESTDIR}${lpm_python_dir}/lpm/_install.py")
  message(STATUS "Installing: ${lpm_file}")
  file(WRITE "${lpm_file}" "# Written by cmake --install: the directory of the installed liblpm.so.0
LIBRARY_DIR = '${lpm_where}'
RELATIVE_TO_PACKAGE = ${lpm_relative}
")
  list(APPEND CMAKE_INSTALL_MANIFEST_FILES "${lpm_file}")
]])
string(CONFIGURE "${LPM_PYTHON_INSTALL_CODE}" LPM_PYTHON_INSTALL_CODE @ONLY)
install(CODE "${LPM_PYTHON_INSTALL_CODE}")
if(EXISTS /usr/bin/python3 AND NOT Python3_EXECUTABLE)
  set(Python3_EXECUTABLE /usr/bin/python3)  # Debian's, where python3-numpy goes
endif()
find_package(Python3 COMPONENTS Interpreter)

# ---- API reference (Doxygen, from the public header alone) -------------------------------
find_package(Doxygen QUIET)
if(DOXYGEN_FOUND)
  set(LPM_DOCS_OUTPUT ${PROJECT_BINARY_DIR}/docs)
  # CI builds with warnings as errors: an undocumented function, parameter or status fails it
  if(LPM_WARNINGS_AS_ERRORS)
    set(LPM_DOCS_WARN_AS_ERROR YES)
  else()
    set(LPM_DOCS_WARN_AS_ERROR NO)
  endif()
  configure_file(docs/Doxyfile.in ${PROJECT_BINARY_DIR}/Doxyfile @ONLY)
  add_custom_target(docs
    COMMAND ${DOXYGEN_EXECUTABLE} ${PROJECT_BINARY_DIR}/Doxyfile
    DEPENDS ${PROJECT_SOURCE_DIR}/include/lpm/lpm.h ${PROJECT_SOURCE_DIR}/docs/Doxyfile.in
    COMMENT "API reference: ${LPM_DOCS_OUTPUT}/html/index.html"
    VERBATIM)
endif()

# ---- tests and examples --------------------------------------------------------------------
if(LPM_BUILD_EXAMPLES)
  add_subdirectory(examples)
  add_subdirectory(bench)
endif()
if(LPM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(LPM_FUZZ)
  add_subdirectory(fuzz)
endif()
