#!/usr/bin/env bash
# Installs the built library into a scratch, non-system prefix and builds and runs hosts against it
# with nothing in the environment to find the library by (no LD_LIBRARY_PATH, PYTHONPATH,
# LPM_LIBRARY): each host has its own RUNPATH to the prefix's lib, as a newcomer's would.
#   C, shared, pkg-config (-Wl,-rpath)        C, static liblpm.a, `pkg-config --static`
#   C, find_package(lpm): lpm::lpm and lpm::lpm_static (CMake's own build RUNPATH)
#   Fortran, lpm::lpm_fortran and plain -llpm_fortran (needs liblpm_fortran.so's $ORIGIN RUNPATH);
#   with MPI, module lpm_mpi (lpm_mpi.mod beside lpm.mod, liblpm_mpi_fortran's $ORIGIN RUNPATH)
#   Python, the installed package (sys.path set in the script), also after the prefix is moved
# Also checks the shared library's exported symbols and SONAME.
# Usage: install_consumer.sh BUILD_DIR SOURCE_DIR C_COMPILER [FORTRAN_COMPILER|-] [PYTHON|-]
set -euo pipefail
build=$1 source=$2 cc=$3 fc=${4:--} python=${5:--}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
# nothing from the environment may help: every build and run goes through `clean`
clean() { env -u LD_LIBRARY_PATH -u LD_RUN_PATH -u LD_PRELOAD -u LIBRARY_PATH -u PYTHONPATH -u PYTHONHOME \
              -u LPM_LIBRARY "$@"; }
needs() { readelf -d "$1" | awk '/\(NEEDED\)/ {gsub(/[][]/, "", $5); print $5}'; }
fail() { echo "install_consumer: FAILED: $*"; exit 1; }
# runs a host (clean) and labels what it printed with how it was built
run_host() {
  local name=$1 out status=0
  shift
  out=$(clean "$@" 2>&1) || status=$?
  while IFS= read -r line; do echo "  $name: $line"; done <<<"$out"
  [ "$status" = 0 ] || fail "$name exited with status $status"
}

prefix="$work/prefix"
cmake --install "$build" --prefix "$prefix" >/dev/null
lib=$(find "$prefix" -name 'liblpm.so.*.*' | head -n 1)
test -f "$prefix/include/lpm/lpm.h"
test -n "$(find "$prefix" -name liblpm.a)"
libdir=$(dirname "$lib")
case "$libdir" in /usr/*|/lib*) fail "scratch prefix $prefix is a system directory" ;; esac

# SONAME carries the major version only
soname=$(objdump -p "$lib" | awk '/SONAME/ {print $2}')
[[ "$soname" =~ ^liblpm\.so\.[0-9]+$ ]] || fail "bad SONAME '$soname'"

# only lpm_* leaves the shared library
others=$(nm -D --defined-only "$lib" | awk '{print $3}' | grep -v '^lpm_' || true)
if [ -n "$others" ]; then echo "exported symbols other than lpm_*:"; echo "$others"; exit 1; fi
echo "exports: $(nm -D --defined-only "$lib" | grep -c ' lpm_') lpm_* symbols, nothing else; SONAME $soname"

# C, shared, pkg-config
pc() { PKG_CONFIG_PATH="$libdir/pkgconfig" pkg-config "$@"; }
# shellcheck disable=SC2046
clean "$cc" -std=c99 -Wall -Wextra -pedantic -Werror "$source/tests/consumer/consumer.c" -o by_pkgconfig \
  $(pc --cflags --libs lpm) -Wl,-rpath,"$libdir"
needs by_pkgconfig | grep -qx "$soname" || fail "by_pkgconfig does not need $soname"
run_host "C, shared, pkg-config" ./by_pkgconfig

# C, static, `pkg-config --static`: liblpm.a (-l:liblpm.a) plus exactly the flags Libs.private gives
read -ra static_libs <<<"$(pc --static --libs lpm)"
echo "pkg-config --static --libs lpm: ${static_libs[*]}"
for i in "${!static_libs[@]}"; do [ "${static_libs[i]}" != -llpm ] || static_libs[i]=-l:liblpm.a; done
# shellcheck disable=SC2046
clean "$cc" -std=c99 -Wall -Wextra -pedantic -Werror "$source/tests/consumer/consumer.c" -o by_pkgconfig_static \
  $(pc --cflags lpm) "${static_libs[@]}"
if needs by_pkgconfig_static | grep -q '^liblpm'; then fail "by_pkgconfig_static needs a shared liblpm"; fi
run_host "C, static, pkg-config --static" ./by_pkgconfig_static

# find_package(lpm): shared, static and (with a Fortran compiler) the module
fortran_options=()
if [ "$fc" != - ]; then fortran_options=(-DLPM_CONSUMER_FORTRAN=ON -DCMAKE_Fortran_COMPILER="$fc"); fi
clean cmake -S "$source/tests/consumer" -B consumer -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_C_COMPILER="$cc" \
  "${fortran_options[@]}" >/dev/null
clean cmake --build consumer >/dev/null
needs consumer/consumer | grep -qx "$soname" || fail "consumer does not need $soname"
if needs consumer/consumer_static | grep -q '^liblpm'; then fail "consumer_static needs a shared liblpm"; fi
run_host "C, find_package, lpm::lpm" consumer/consumer
run_host "C, find_package, lpm::lpm_static" consumer/consumer_static

# Fortran
if [ "$fc" != - ]; then
  flib=$(find "$prefix" -name 'liblpm_fortran.so.*.*' | head -n 1)
  test -n "$flib" || fail "no liblpm_fortran.so installed"
  runpath=$(readelf -d "$flib" | awk '/\(RUNPATH\)/ {print $5}')
  echo "liblpm_fortran RUNPATH: $runpath"
  # shellcheck disable=SC2016
  [[ "$runpath" == *'$ORIGIN'* ]] || fail "liblpm_fortran.so has no \$ORIGIN RUNPATH ('$runpath')"
  run_host "Fortran, find_package, lpm::lpm_fortran" consumer/consumer_fortran
  # -llpm_fortran alone: the host needs liblpm.so.0 only through liblpm_fortran.so, whose own
  # RUNPATH must find it (the host's RUNPATH does not serve its libraries' dependencies)
  clean "$fc" -std=f2008 -Wall -Werror -I"$prefix/include/lpm/fortran" "$source/tests/consumer/consumer.f90" \
    -o by_llpm_fortran -L"$libdir" -llpm_fortran -Wl,-rpath,"$libdir"
  if needs by_llpm_fortran | grep -qx "$soname"; then fail "by_llpm_fortran needs $soname itself: proves nothing"; fi
  run_host "Fortran, -llpm_fortran" ./by_llpm_fortran
  # module lpm_mpi where the library was built with MPI: lpm_mpi.mod beside lpm.mod, and a host
  # linked with -llpm_mpi_fortran -llpm_fortran runs (no MPI call) with the prefix's lib alone
  if [ -n "$(find "$prefix" -name 'liblpm_mpi.so.*.*')" ]; then
    mflib=$(find "$prefix" -name 'liblpm_mpi_fortran.so.*.*' | head -n 1)
    test -n "$mflib" || fail "liblpm_mpi is installed but no liblpm_mpi_fortran.so"
    test -f "$prefix/include/lpm/fortran/lpm_mpi.mod" || fail "no lpm_mpi.mod beside lpm.mod"
    runpath=$(readelf -d "$mflib" | awk '/\(RUNPATH\)/ {print $5}')
    # shellcheck disable=SC2016
    [[ "$runpath" == *'$ORIGIN'* ]] || fail "liblpm_mpi_fortran.so has no \$ORIGIN RUNPATH ('$runpath')"
    clean "$fc" -std=f2008 -Wall -Werror -I"$prefix/include/lpm/fortran" "$source/tests/consumer/consumer_mpi.f90" \
      -o by_llpm_mpi_fortran -L"$libdir" -llpm_mpi_fortran -llpm_fortran -Wl,-rpath,"$libdir"
    run_host "Fortran, module lpm_mpi, -llpm_mpi_fortran" ./by_llpm_mpi_fortran
  fi
fi

# Python: the installed package finds the library installed beside it
pysite=$(find "$prefix" -type d -name lpm -path '*python*' | head -n 1)
pysite=$(dirname "$pysite")
python_host() {
  run_host "Python, installed package" "$python" -c '
import sys
sys.path.insert(0, sys.argv[1])
import lpm
assert lpm.__file__.startswith(sys.argv[1]), lpm.__file__
scene = lpm.Scene({"lattice.nx": 8, "lattice.ny": 8, "lattice.dx": 0.1, "lattice.dy": 0.1, "time.dt": 0.1,
                   "particle.diameter": 1e-3, "particle.density": 2500})
sim = lpm.Simulation(scene)
sim.add_particles([0.41], [0.42], [0.1], [0.0])
sim.step(3)
assert sim.get("particles") == 1.0
print("lumped %s from %s, %g particle after 3 steps" % (lpm.version(), lpm._lib._name, sim.get("particles")))
' "$1"
}
if [ "$python" != - ]; then
  python_host "$pysite"
  # the tree moved elsewhere: the package's path to the library is relative
  mv "$prefix" "$work/moved"
  python_host "${pysite/#$prefix/$work/moved}"
fi
echo "install_consumer: all hosts ran from $prefix"
