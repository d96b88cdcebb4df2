#!/usr/bin/env bash
# Builds the libFuzzer targets (clang, ASan + UBSan) and fuzzes each for SECONDS (default 60),
# starting from the committed corpus in fuzz/corpus/ (which it does not change; new inputs go
# to a scratch folder). Usage: bash scripts/fuzz.sh [SECONDS]
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
bash scripts/setup-debian.sh clang libclang-rt-14-dev
cmake --preset fuzz >/dev/null
cmake --build --preset fuzz
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
for target in scene_file scene_set checkpoint; do
  mkdir -p "$work/$target"
  echo "== fuzzing $target for ${seconds}s"
  dict=()
  [ "$target" != checkpoint ] && dict=(-dict=fuzz/scene.dict)
  ASAN_OPTIONS=detect_leaks=1 ./build/fuzz/fuzz/fuzz_$target "${dict[@]}" -max_total_time="$seconds" \
    -rss_limit_mb=2048 -print_final_stats=1 "$work/$target" "fuzz/corpus/$target" 2>&1 | tail -n 12
done
