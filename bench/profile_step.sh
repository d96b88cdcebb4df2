#!/usr/bin/env bash
# Instruction profile of the step (callgrind), behind docs/performance-profile.md.
#
#   bench/profile_step.sh [BUILD_DIR] [N] [STEPS] [WIDE_N]
#
# For each effect set of bench/step_benchmark (its --case SET: 0 advection, 1 +drag+gravity,
# 2 +collisions, 3 +diffusion, 4 +drag+gravity+packing, 5 +hindered drag+gravity+packing,
# 7 +kinetic collisions (conservative dispersion), 8 +kinetic collisions+diffusion (3-point
# stencil), 9 diffusion only at D_B dt/dx^2 = 10; set 6, the disabled effects, is not profiled)
# on an N x N lattice (default 256; set 9 on WIDE_N x WIDE_N, default 16: its wide stencil makes
# 47 x 47 pieces of every quasi-particle), every cell occupied, one thread: the instructions of all
# lpm_sim_step calls (one warm-up step and STEPS timed ones, default 5) per cell update, and the
# functions with the largest shares (inlined code counts in the function it was inlined into).
# Then the reference experiment's realisation, by library call. Instruction counts do not depend
# on the machine's load, unlike times. The bytes a step moves
# are not measured here: cachegrind simulates the host's last-level cache, and a shared L3 of
# hundreds of MB (this machine's) holds a 256² lattice whole, so its misses are the first touches
# only; bench/step_benchmark counts the bytes per cell update from the state's layout.
set -euo pipefail
usage() { # the comment above, from "For each"
    printf 'usage: bench/profile_step.sh [BUILD_DIR] [N] [STEPS] [WIDE_N]\n\n'
    sed -n '/^# For each/,/^[^#]/s/^# //p' "$0"
}
case ${1:-} in
    --help | -h) usage; exit 0 ;;
    -?*) echo "profile_step: unknown option $1" >&2; usage >&2; exit 2 ;;
esac
[ $# -le 4 ] || { echo "profile_step: at most 4 arguments" >&2; usage >&2; exit 2; }
build=${1:-build/default}
n=${2:-256}
steps=${3:-5}
wide_n=${4:-16}
bench=$build/bench/step_benchmark
command -v valgrind >/dev/null || { echo "profile_step: valgrind is needed" >&2; exit 1; }
[ -x "$bench" ] || { echo "profile_step: no $bench (build the default preset first)" >&2; exit 1; }
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
# indexed by step_benchmark's set numbers (its set_names)
names=("advection" "+drag+gravity" "+collisions" "+diffusion" "+drag+gravity+packing"
       "+hindered drag+gravity+packing" "advection, others named but off"
       "+kinetic collisions (conservative dispersion)" "+kinetic collisions+diffusion (3-point stencil)"
       "diffusion only, D_B Δt/Δx² = 10")
for set in 0 1 2 3 4 5 7 8 9; do
    size=$n
    [ "$set" -ne 9 ] || size=$wide_n
    valgrind --tool=callgrind --toggle-collect=lpm_sim_step --callgrind-out-file="$out/cg.$set" \
        "$bench" --case "$size,$set,1,1" --steps "$steps" >/dev/null 2>&1
    total=$(callgrind_annotate "$out/cg.$set" 2>/dev/null | awk '/PROGRAM TOTALS/ {gsub(",", "", $1); print $1}')
    updates=$(( size * size * (steps + 1) ))
    echo "## ${names[$set]}: $(( total / updates )) instructions per cell update ($total for $((steps + 1)) steps of ${size}²)"
    echo
    echo "| function | share |"
    echo "|---|---|"
    callgrind_annotate "$out/cg.$set" 2>/dev/null |
        awk -v total="$total" '/file:function/ {on = 1; next}
             on && /^ *[0-9,]+ / {
                 count = $1; gsub(",", "", count)
                 name = $0; sub(/^[^:]*:/, "", name); sub(/ \[.*$/, "", name)
                 sub(/\(.*$/, "", name); sub(/^.* lpm::/, "lpm::", name); sub(/advance_cell<.*/, "advance_cell", name)
                 gsub(/\|/, "\\|", name)
                 if (count / total >= 0.02) printf "| `%s` | %.1f %% |\n", name, 100 * count / total
             }' | head -8
    echo
done
# The reference experiment's realisation (create, bin, step, read, destroy; and the host's own
# particle generation and class fit, which bench/step_benchmark times with it), by library call.
realisations=5
valgrind --tool=callgrind --callgrind-out-file="$out/cg.reference" "$bench" --realisations "$realisations" >/dev/null 2>&1
callgrind_annotate --inclusive=yes "$out/cg.reference" 2>/dev/null > "$out/reference.txt"
inclusive() { # the inclusive count of function $1, 0 where it never ran
    awk -v f="$1" '{ name = $0; sub(/^[^:]*:/, "", name); sub(/ \[.*$/, "", name)
                     if (name == f) { count = $1; gsub(",", "", count); print count; found = 1; exit } }
                   END { if (!found) print 0 }' "$out/reference.txt"
}
whole=$(inclusive hs_realisation)
[ "$whole" -gt 0 ] || whole=$(inclusive realise.constprop.0)
echo "## reference experiment: $(( whole / realisations )) instructions per realisation ($whole for $realisations, 151² cells, 28 900 particles, one step with the paper's collisions)"
echo
echo "| part | instructions per realisation | share |"
echo "|---|---|---|"
library=0
for call in lpm_scene_create lpm_sim_create lpm_sim_add_particles lpm_sim_step lpm_sim_get_field lpm_sim_destroy lpm_scene_destroy; do
    count=$(inclusive "$call")
    library=$(( library + count ))
    [ "$count" -eq 0 ] || printf '| `%s` | %d | %.1f %% |\n' "$call" $(( count / realisations )) "$(awk -v a="$count" -v b="$whole" 'BEGIN { print 100 * a / b }')"
done
printf '| the host (particles drawn, class fit) | %d | %.1f %% |\n' $(( (whole - library) / realisations )) "$(awk -v a="$(( whole - library ))" -v b="$whole" 'BEGIN { print 100 * a / b }')"
echo
