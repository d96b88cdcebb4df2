#!/usr/bin/env bash
# The same scene driven from C, Fortran and Python gives the same fields, bit for bit.
# Usage: compare_hosts.sh C_HOST FORTRAN_HOST|- PYTHON PYTHON_HOST LIBRARY PYTHONPATH
set -euo pipefail
c_host=$1 fortran_host=$2 python=$3 python_host=$4 library=$5 pythonpath=$6
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$c_host" "$work/c.bin"
if [ "$fortran_host" != "-" ]; then
  "$fortran_host" "$work/fortran.bin"
  cmp "$work/c.bin" "$work/fortran.bin" && echo "Fortran host: fields identical to the C host's"
fi
LPM_LIBRARY="$library" PYTHONPATH="$pythonpath" "$python" "$python_host" "$work/python.bin"
cmp "$work/c.bin" "$work/python.bin" && echo "Python host: fields identical to the C host's"
