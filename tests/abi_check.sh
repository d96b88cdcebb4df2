#!/usr/bin/env bash
# Compares the ABI of the built liblpm.so with the committed baseline (abi/liblpm.abi, from
# Debian's abigail-tools). Additions are fine; a change that breaks existing hosts fails.
#   abi_check.sh LIBRARY SOURCE_DIR            check
#   abi_check.sh LIBRARY SOURCE_DIR --update   write a new baseline (only with a SONAME bump
#                                              or for additions, and say so in the commit)
set -euo pipefail
library=$1 source=$2 mode=${3:-check}
baseline="$source/abi/liblpm.abi"
if ! command -v abidw >/dev/null; then echo "abidw not found (apt-get install abigail-tools)"; exit 1; fi
if [ "$mode" = "--update" ]; then
  mkdir -p "$source/abi"
  abidw --headers-dir "$source/include/lpm" --drop-private-types --exported-interfaces-only --no-corpus-path --out-file "$baseline" "$library"
  echo "wrote $baseline"
  exit 0
fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
abidw --headers-dir "$source/include/lpm" --drop-private-types --exported-interfaces-only --no-corpus-path --out-file "$work/now.abi" "$library"
set +e
# Additions (new functions, new enumerators at the end) are compatible; with added symbols left
# out, any remaining difference changes what existing hosts were built against.
abidiff --no-added-syms "$baseline" "$work/now.abi" > "$work/report.txt"
rc=$?
abidiff "$baseline" "$work/now.abi" > "$work/all.txt"
all=$?
set -e
cat "$work/report.txt"
# abidiff's exit status is a bit field: 1 error, 2 usage, 4 ABI change, 8 incompatible change
if (( rc != 0 )); then
  echo "ABI check FAILED (abidiff status $rc): existing interfaces differ from abi/liblpm.abi"
  exit 1
fi
if (( all != 0 )); then cat "$work/all.txt"; echo "ABI check: additions only"; else echo "ABI check: identical to the baseline"; fi
