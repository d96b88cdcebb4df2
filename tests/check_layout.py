#!/usr/bin/env python3
"""The source layout's rules (docs/architecture.md), checked over src/:

  * every file sits in one of the parts: api, mpi, io, engine, model, scene, base;
  * a part includes the project's headers only from the parts it may use:
        base   -> base
        scene  -> base, scene
        model  -> base, model, and scene/config.hpp (the typed configuration) only
        engine -> base, scene, model, engine
        io     -> base, scene, model, engine, io
        api    -> everything, and the public header lpm/lpm.h
        mpi    -> mpi, api/distributed_hook.hpp and engine/communicator.hpp only, and the
                  public headers (it is liblpm_mpi: MPI stays there)
  * only the C boundaries (api/, mpi/) know the C API: no other part includes a public header
    or names lpm_status or a status; only mpi/ names MPI;
  * model/ knows nothing of threads, blocks, ranks or transports;
  * no file is longer than 400 lines.

  check_layout.py SRC_DIR         check a tree (exit 1 and a line per breach)
  check_layout.py --self-test     show that each kind of breach is caught, on copies of src/
  check_layout.py --dot           the rules as a Graphviz graph (docs/architecture.dot)
  check_layout.py --dot-current DOT [SVG DOT_PROGRAM]
                                  DOT (and SVG, made by DOT_PROGRAM) are what the rules make now
"""
import pathlib
import re
import shutil
import sys
import tempfile

PARTS = ["api", "mpi", "io", "engine", "model", "scene", "base"]
C_BOUNDARIES = {"api", "mpi"}
MAY_USE = {
    "base": {"base"},
    "scene": {"base", "scene"},
    "model": {"base", "model"},
    "engine": {"base", "scene", "model", "engine"},
    "io": {"base", "scene", "model", "engine", "io"},
    "api": set(PARTS) - {"mpi"},
    "mpi": {"mpi"},
}
# single headers a part may use from a part it otherwise may not
EXTRA_HEADERS = {"model": {"scene/config.hpp"}, "mpi": {"api/distributed_hook.hpp", "engine/communicator.hpp"}}
MPI_NAME = re.compile(r"\bMPI_\w+|#\s*include\s*<mpi\.h>")
MAX_LINES = 400
INCLUDE = re.compile(r'^\s*#\s*include\s*"([^"]+)"', re.M)
C_API = re.compile(r"\blpm_status\b|\bLPM_OK\b|\bLPM_ERROR_\w+")
# what model/ must not know: threads, the schedule's blocks, ranks and what crosses the box
MODEL_FORBIDDEN = re.compile(
    r"\bomp_\w+|#\s*pragma\s+omp|\b_OPENMP\b|std::thread|\bpthread\w*|\bMPI_\w+|\bTransport\b|\bSchedule\b|"
    r"\bband_\w*|\bblock_totals\b|\brank\b")
SOURCE_SUFFIXES = {".hpp", ".cpp", ".h", ".c", ".map"}


def strip_comments(text):
    text = re.sub(r"/\*.*?\*/", "", text, flags=re.S)
    return re.sub(r"//[^\n]*", "", text)


def check(src):
    src = pathlib.Path(src)
    breaches = []
    for path in sorted(p for p in src.rglob("*") if p.is_file()):
        relative = path.relative_to(src)
        if path.suffix not in SOURCE_SUFFIXES:
            continue
        if len(relative.parts) < 2 or relative.parts[0] not in PARTS:
            breaches.append(f"{relative}: not in one of the parts {', '.join(PARTS)}")
            continue
        part = relative.parts[0]
        text = path.read_text()
        lines = text.count("\n")
        if lines > MAX_LINES:
            breaches.append(f"{relative}: {lines} lines, more than {MAX_LINES}")
        for header in INCLUDE.findall(text):
            if header.startswith("lpm/"):
                if part not in C_BOUNDARIES:
                    breaches.append(f"{relative}: includes the public C header; only api/ and mpi/ may")
                continue
            used = header.split("/")[0]
            if used not in PARTS:
                breaches.append(f"{relative}: includes \"{header}\", which names no part")
            elif used not in MAY_USE[part] and header not in EXTRA_HEADERS.get(part, set()):
                breaches.append(f"{relative}: {part}/ includes \"{header}\"; {part}/ may use only "
                                + ", ".join(sorted(MAY_USE[part] | EXTRA_HEADERS.get(part, set()))))
        code = strip_comments(text)
        if part != "mpi" and MPI_NAME.search(code):
            breaches.append(f"{relative}: names MPI ({MPI_NAME.search(code).group(0)}); only mpi/ may")
        if part not in C_BOUNDARIES and C_API.search(code):
            breaches.append(f"{relative}: names the C API's status ({C_API.search(code).group(0)}); "
                            "only api/ maps the library's errors to lpm_status")
        if part == "model" and MODEL_FORBIDDEN.search(code):
            breaches.append(f"{relative}: model/ names '{MODEL_FORBIDDEN.search(code).group(0)}' "
                            "(threads, blocks, ranks and transports belong to engine/)")
    return breaches


def self_test(src):
    """Each kind of breach, planted in a copy of the tree, must be reported."""
    plants = [
        ("model/collisions.hpp", '#include "engine/schedule.hpp"\n', "includes \"engine/schedule.hpp\""),
        ("model/forces.hpp", '#include "io/fields.hpp"\n', "includes \"io/fields.hpp\""),
        ("model/diffusion.hpp", '#include "api/handles.hpp"\n', "includes \"api/handles.hpp\""),
        ("scene/config.hpp", '#include "engine/totals.hpp"\n', "includes \"engine/totals.hpp\""),
        ("engine/totals.hpp", '#include "io/fields.hpp"\n', "includes \"io/fields.hpp\""),
        ("engine/piece.hpp", '#include "lpm/lpm.h"\n', "public C header"),
        ("io/fields.hpp", "inline int f() { return LPM_ERROR_CORRUPT; }\n", "C API's status"),
        ("model/recombination.hpp", "inline int threads() { return omp_get_max_threads(); }\n", "omp_get_max_threads"),
        ("model/displacement.hpp", "// fine in a comment: omp_get_num_threads, lpm_status\n", None),
        ("engine/rollback.hpp", "// line\n" * (MAX_LINES + 1), "more than"),
        ("loose.cpp", "int x;\n", "not in one of the parts"),
    ]
    failures = 0
    with tempfile.TemporaryDirectory() as scratch:
        for target, text, expected in plants:
            tree = pathlib.Path(scratch) / "src"
            if tree.exists():
                shutil.rmtree(tree)
            shutil.copytree(src, tree)
            path = tree / target
            path.write_text((path.read_text() if path.exists() else "") + text)
            found = check(tree)
            caught = any(expected in line for line in found) if expected else not found
            print(f"{'ok' if caught else 'MISSED'}: {target} + {text.splitlines()[0][:60]!r}"
                  + ("" if caught else f" -> {found}"))
            failures += not caught
    return len(plants) - failures, failures


ROLES = {
    "api": "api/\\nthe C boundary: entry points,\\nhandles, status codes",
    "mpi": "mpi/ (liblpm_mpi)\\nthe MPI entry points,\\nthe Communicator over MPI",
    "io": "io/\\nfields and scalars by name,\\nbinning, checkpoints",
    "engine": "engine/\\nstate buffers, step pipeline,\\nschedule, rollback, transport",
    "model": "model/\\none header per stage:\\nforces ... boundaries",
    "scene": "scene/\\nparameters, scene files,\\ntyped configuration",
    "base": "base/\\nvectors, the library's errors",
}


def dot():
    """The parts and what each may use, drawn from the same table the check uses."""
    lines = ["// Made by tests/check_layout.py --dot from the rules it checks; do not edit.",
             "digraph layout {",
             '  graph [rankdir=TB, nodesep=0.35, ranksep=0.45, fontname="Helvetica"];',
             '  node [shape=box, style="rounded,filled", fillcolor="#eef3fb", fontname="Helvetica", fontsize=11];',
             '  edge [color="#4a6fa5", arrowsize=0.7];',
             '  host [label="host program\\n(C, C++, Fortran, Python)", shape=box, style="rounded,dashed"];',
             '  host -> api [label=" lpm/lpm.h", fontname="Helvetica", fontsize=10];']
    for part in PARTS:
        lines.append(f'  {part} [label="{ROLES[part]}"];')
    # only the direct uses the layout is built on: api -> io -> engine -> model -> scene -> base
    # (every part may also use base; the transitive ones are implied by the arrows)
    chain = [("api", "io"), ("io", "engine"), ("engine", "model"), ("engine", "scene"), ("model", "base"),
             ("scene", "base"), ("engine", "base")]
    for user, used in chain:
        assert used in MAY_USE[user], (user, used)
        lines.append(f"  {user} -> {used};")
    lines.append('  mpi_host [label="MPI host program", shape=box, style="rounded,dashed"];')
    lines.append('  mpi_host -> mpi [label=" lpm/lpm_mpi.h", fontname="Helvetica", fontsize=10];')
    for part, headers in EXTRA_HEADERS.items():
        for header in sorted(headers):
            lines.append(f'  {part} -> {header.split("/")[0]} [style=dashed, label=" {header}", '
                         'fontname="Helvetica", fontsize=10];')
    lines.append("}")
    return "\n".join(lines) + "\n"


def main(argv):
    if len(argv) > 1 and argv[1] == "--dot":
        sys.stdout.write(dot())
        return 0
    if len(argv) > 2 and argv[1] == "--dot-current":
        stale = []
        if pathlib.Path(argv[2]).read_text() != dot():
            stale.append(argv[2])
        if len(argv) > 4:
            import subprocess
            svg = subprocess.run([argv[4], "-Tsvg"], input=dot(), capture_output=True, text=True, check=True).stdout
            if pathlib.Path(argv[3]).read_text() != svg:
                stale.append(argv[3])
        for path in stale:
            print(f"{path} is stale: make it with tests/check_layout.py --dot (then dot -Tsvg)")
        print("1 passed, 0 failed" if not stale else "0 passed, 1 failed")
        return 1 if stale else 0
    src = pathlib.Path(__file__).resolve().parent.parent / "src"
    if len(argv) > 1 and argv[1] == "--self-test":
        breaches = check(src)
        if breaches:
            print("the tree itself breaks the rules:\n" + "\n".join(breaches))
            return 1
        passed, failures = self_test(src)
        print(f"{passed} passed, {failures} failed")
        return 1 if failures else 0
    breaches = check(argv[1] if len(argv) > 1 else src)
    for line in breaches:
        print(line)
    print(f"layout: {len(breaches)} breach(es)" if breaches else "layout: every rule holds")
    return 1 if breaches else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
