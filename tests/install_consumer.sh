#!/usr/bin/env bash
# Installs the built library into a scratch prefix and builds a host against it twice: with
# pkg-config and with find_package(lpm). Also checks the shared library's exported symbols and
# SONAME. Usage: install_consumer.sh BUILD_DIR SOURCE_DIR C_COMPILER
set -euo pipefail
build=$1 source=$2 cc=$3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cmake --install "$build" --prefix "$work/prefix" >/dev/null
lib=$(find "$work/prefix" -name 'liblpm.so.*.*' | head -n 1)
test -f "$work/prefix/include/lpm/lpm.h"
test -n "$(find "$work/prefix" -name liblpm.a)"
libdir=$(dirname "$lib")

# SONAME carries the major version only
soname=$(objdump -p "$lib" | awk '/SONAME/ {print $2}')
[[ "$soname" =~ ^liblpm\.so\.[0-9]+$ ]] || { echo "bad SONAME '$soname'"; exit 1; }

# only lpm_* leaves the shared library
others=$(nm -D --defined-only "$lib" | awk '{print $3}' | grep -v '^lpm_' || true)
if [ -n "$others" ]; then echo "exported symbols other than lpm_*:"; echo "$others"; exit 1; fi
echo "exports: $(nm -D --defined-only "$lib" | grep -c ' lpm_') lpm_* symbols, nothing else; SONAME $soname"

# pkg-config
export PKG_CONFIG_PATH="$libdir/pkgconfig"
# shellcheck disable=SC2046
"$cc" -std=c99 -Wall -Wextra -pedantic -Werror "$source/tests/consumer/consumer.c" -o "$work/by_pkgconfig" \
  $(pkg-config --cflags --libs lpm) -Wl,-rpath,"$libdir"
"$work/by_pkgconfig"

# find_package(lpm)
cmake -S "$source/tests/consumer" -B "$work/consumer" -DCMAKE_PREFIX_PATH="$work/prefix" \
  -DCMAKE_C_COMPILER="$cc" -DCMAKE_BUILD_RPATH="$libdir" >/dev/null
cmake --build "$work/consumer" >/dev/null
"$work/consumer/consumer"
