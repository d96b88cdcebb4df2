#!/usr/bin/env bash
# The main job: set up, build (Release) and run the paper's hindered-settling experiment
# (docs/model.md §7): 50 realisations, e = 0.8, beta = mu_c = 0.1; prints n, C, r and writes
# hindered-out/classes.csv and hindered-out/fit.png, then the n of the reading the sweep found
# closest to the paper's. Arguments go to the program (e.g. --e 0.5 --radial g0_h; --help lists
# them; `--sweep --docs docs/hindered-settling.md --out docs/img` regenerates the study).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup-debian.sh gnuplot-nox
cmake --preset default >/dev/null
cmake --build --preset default
./build/default/examples/hindered_settling "$@"
