#!/usr/bin/env bash
# Every example and study program answers --list-parameters with every scene parameter the
# library knows (the names list_parameters prints for docs/parameters.md), exit 0, in a scratch
# directory it leaves empty.
#   list_parameters_option.sh LIST_PARAMETERS PYTHON|- PROGRAM...
set -euo pipefail
list=$1 python=$2
shift 2
names=$("$list" | sed -n 's/^| `\([^`]*\)` |.*/\1/p')
[ -n "$names" ] || { echo "list_parameters printed no names"; exit 1; }
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
failed=0 checked=0
for program in "$@"; do
    program=$(realpath "$program")
    case "$program" in
        *.py) [ "$python" = - ] && continue; command=("$python" "$program") ;;
        *) command=("$program") ;;
    esac
    name=$(basename "$program")
    status=0
    (cd "$scratch" && "${command[@]}" --list-parameters > "$scratch/.out" 2> "$scratch/.err") || status=$?
    checked=$((checked + 1))
    if [ "$status" -ne 0 ]; then
        echo "FAIL $name --list-parameters: exit status $status ($(head -c 300 "$scratch/.err"))"
        failed=$((failed + 1)); rm -f "$scratch/.out" "$scratch/.err"; continue
    fi
    missing=$(for n in $names; do grep -q "^$n " "$scratch/.out" || echo "$n"; done)
    if [ -n "$missing" ]; then echo "FAIL $name: does not list $(echo $missing)"; failed=$((failed + 1)); fi
    rm -f "$scratch/.out" "$scratch/.err"
    if [ -n "$(ls -A "$scratch")" ]; then echo "FAIL $name wrote $(ls -A "$scratch")"; failed=$((failed + 1)); rm -rf "${scratch:?}"/*; fi
done
echo "$checked programs list $(echo "$names" | wc -l) parameters; $((checked - failed)) passed, $failed failed"
[ "$failed" -eq 0 ]
