#!/usr/bin/env bash
# The main job: set up, build (Release) and run the reference scene demo.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup-debian.sh
cmake --preset default >/dev/null
cmake --build --preset default
./build/default/examples/settling_cloud "$@"
