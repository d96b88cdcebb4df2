#!/usr/bin/env bash
# The whole test suite, on Debian 12 (as root: installs what is missing):
#   1. optimised build with debug info, warnings as errors: every test (ctest), including the
#      Fortran and Python bindings, the installed-library consumers, the ABI check, the source
#      layout's rules and liblpm_mpi against the serial library on 1-4 ranks (Open MPI; with module
#      lpm_mpi, Python's comm= through mpi4py and the MPI examples), and the
#      API reference (Doxygen: a warning fails it);
#   2. the C API tests under valgrind memcheck;
#   3. the same tests built with AddressSanitizer + UndefinedBehaviorSanitizer;
#   4. a short libFuzzer run of each fuzz target (FUZZ_SECONDS, default 60) from fuzz/corpus.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup-debian.sh gfortran python3 python3-numpy abigail-tools valgrind clang libclang-rt-14-dev \
  doxygen graphviz libopenmpi-dev openmpi-bin python3-mpi4py
echo "== build (RelWithDebInfo, warnings as errors) and ctest"
cmake --preset ci >/dev/null
cmake --build --preset ci
ctest --preset ci
echo "== API reference (Doxygen, warnings as errors)"
cmake --build --preset ci --target docs
echo "== C API tests under valgrind memcheck"
# valgrind runs threads one at a time: OpenMP must sleep, not spin, while it waits
export OMP_WAIT_POLICY=passive GOMP_SPINCOUNT=0
for test in build/ci/tests/test_*; do
  # the MPI tests run under mpirun (ctest mpi_np1..4, mpi_fortran_np2/3), and Open MPI's own
  # memory use is not ours
  case "$(basename "$test")" in test_mpi | test_mpi_fortran) continue ;; esac
  # LPM_TEST_NO_RLIMIT: valgrind aborts where operator new fails under a capped address space
  # instead of throwing, so the allocation-failure tests run in the plain and sanitizer builds only
  if ! LPM_TEST_QUICK=1 LPM_TEST_NO_RLIMIT=1 valgrind --error-exitcode=99 --leak-check=full --errors-for-leak-kinds=definite -q \
      "$test" > "build/ci/$(basename "$test").valgrind.log" 2>&1; then
    cat "build/ci/$(basename "$test").valgrind.log"
    echo "valgrind: $(basename "$test") FAILED"
    exit 1
  fi
  echo "valgrind: $(basename "$test") clean"
done
echo "== sanitizer build (ASan + UBSan) and ctest"
cmake --preset sanitize >/dev/null
cmake --build --preset sanitize
ctest --preset sanitize
echo "== fuzzing"
bash scripts/fuzz.sh "${FUZZ_SECONDS:-60}"
