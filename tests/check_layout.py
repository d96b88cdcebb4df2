#!/usr/bin/env python3
"""The source layout's rules (docs/architecture.md), checked over src/:

  * every file sits in one of the parts: api, io, engine, model, scene, base;
  * a part includes the project's headers only from the parts it may use:
        base   -> base
        scene  -> base, scene
        model  -> base, model, and scene/config.hpp (the typed configuration) only
        engine -> base, scene, model, engine
        io     -> base, scene, model, engine, io
        api    -> everything, and the public header lpm/lpm.h
  * only api/ knows the C API: no other part includes lpm/lpm.h or names lpm_status or a status;
  * model/ knows nothing of threads, blocks, ranks or transports;
  * no file is longer than 400 lines.

  check_layout.py SRC_DIR         check a tree (exit 1 and a line per breach)
  check_layout.py --self-test     show that each kind of breach is caught, on copies of src/
"""
import pathlib
import re
import shutil
import sys
import tempfile

PARTS = ["api", "io", "engine", "model", "scene", "base"]
MAY_USE = {
    "base": {"base"},
    "scene": {"base", "scene"},
    "model": {"base", "model"},
    "engine": {"base", "scene", "model", "engine"},
    "io": {"base", "scene", "model", "engine", "io"},
    "api": set(PARTS),
}
# single headers a part may use from a part it otherwise may not
EXTRA_HEADERS = {"model": {"scene/config.hpp"}}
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
            if header == "lpm/lpm.h":
                if part != "api":
                    breaches.append(f"{relative}: includes the public C header; only api/ may")
                continue
            used = header.split("/")[0]
            if used not in PARTS:
                breaches.append(f"{relative}: includes \"{header}\", which names no part")
            elif used not in MAY_USE[part] and header not in EXTRA_HEADERS.get(part, set()):
                breaches.append(f"{relative}: {part}/ includes \"{header}\"; {part}/ may use only "
                                + ", ".join(sorted(MAY_USE[part] | EXTRA_HEADERS.get(part, set()))))
        code = strip_comments(text)
        if part != "api" and C_API.search(code):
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


def main(argv):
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
