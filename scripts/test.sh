#!/usr/bin/env bash
# The whole test suite: set up, build with warnings as errors, run every test; then the same
# tests built with AddressSanitizer and UndefinedBehaviorSanitizer.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup-debian.sh gfortran python3 python3-numpy abigail-tools
echo "== release build, warnings as errors"
cmake --preset ci >/dev/null
cmake --build --preset ci
ctest --preset ci
echo "== sanitizer build (ASan + UBSan)"
cmake --preset sanitize >/dev/null
cmake --build --preset sanitize
ctest --preset sanitize
