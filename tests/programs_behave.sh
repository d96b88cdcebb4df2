#!/usr/bin/env bash
# Every example and study program answers the command line the same way, and writes nothing it
# was not asked to write:
#   PROGRAM --help            exit 0, its usage on stdout ("usage: " and its name), nothing on stderr
#   PROGRAM --no-such-option  exit 2, its usage on stderr, nothing on stdout
# each run in an empty scratch directory that must still be empty afterwards (no file called
# --help, no docs/ relative to the current directory).
# Usage: programs_behave.sh PYTHON PROGRAM...   (a PROGRAM ending in .py runs under PYTHON, one
# ending in .sh under bash)
set -uo pipefail
python=$1
shift
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
failures=0

fail() {
    echo "FAIL: $*"
    failures=$((failures + 1))
}

# run PROGRAM ARG: exit status in $status, output in $scratch.out and $scratch.err
run() {
    local program=$1 arg=$2 command=("$1")
    case $program in
        *.py) command=("$python" "$program") ;;
        *.sh) command=(bash "$program") ;;
    esac
    mkdir "$scratch/cwd"
    (cd "$scratch/cwd" && timeout 60 "${command[@]}" "$arg" >"$scratch/out" 2>"$scratch/err")
    status=$?
    local left
    left=$(ls -A "$scratch/cwd")
    [ -z "$left" ] || fail "$(basename "$program") $arg wrote into the current directory: $left"
    rm -rf "$scratch/cwd"
}

for program in "$@"; do
    before=$failures
    name=$(basename "$program")
    name=${name%.sh}

    run "$program" --help
    [ "$status" -eq 0 ] || fail "$name --help: exit status $status, not 0"
    grep -q "usage: .*${name}" "$scratch/out" || fail "$name --help: no 'usage: ... $name' on stdout"
    [ ! -s "$scratch/err" ] || fail "$name --help: wrote to stderr: $(head -c 300 "$scratch/err")"

    run "$program" --no-such-option
    [ "$status" -eq 2 ] || fail "$name --no-such-option: exit status $status, not 2"
    grep -q "usage: .*${name}" "$scratch/err" || fail "$name --no-such-option: no 'usage: ... $name' on stderr"
    [ ! -s "$scratch/out" ] || fail "$name --no-such-option: wrote to stdout: $(head -c 300 "$scratch/out")"

    [ "$failures" -ne "$before" ] || echo "ok: $name"
done
[ "$failures" -eq 0 ] || { echo "$failures failures"; exit 1; }
echo "all $# programs behave"
