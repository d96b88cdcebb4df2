#!/usr/bin/env bash
# The same scenes driven from C, Fortran and Python give the same fields, bit for bit: the 2-D
# rotating flow (rotating_flow) and the 3-D settling box (settling_3d).
# Usage: compare_hosts.sh PYTHON LIBRARY PYTHONPATH ROTATING_C ROTATING_FORTRAN|- ROTATING_PY
#                         SETTLING_3D_C SETTLING_3D_FORTRAN|- SETTLING_3D_PY
set -euo pipefail
python=$1 library=$2 pythonpath=$3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# compare SCENE FORTRAN_HOST|- PYTHON_HOST C_COMMAND...: each host writes its fields to the file
# given as its last argument
compare() {
  local scene=$1 fortran_host=$2 python_host=$3
  shift 3
  "$@" "$work/$scene.c.bin"
  if [ "$fortran_host" != "-" ]; then
    "$fortran_host" "$work/$scene.fortran.bin"
    cmp "$work/$scene.c.bin" "$work/$scene.fortran.bin" && echo "$scene: Fortran host's fields identical to the C host's"
  fi
  LPM_LIBRARY="$library" PYTHONPATH="$pythonpath" "$python" "$python_host" "$work/$scene.python.bin"
  cmp "$work/$scene.c.bin" "$work/$scene.python.bin" && echo "$scene: Python host's fields identical to the C host's"
}

compare rotating_flow "$5" "$6" "$4"
compare settling_3d "$8" "$9" "$7" --out "$work/settling-3d-out" --fields
