#!/usr/bin/env python3
"""README.md's code snippets, compiled and run against the library just built, so they cannot
drift from the API. A snippet is the fenced block between

    <!-- snippet LANG ...: begin -->
    <!-- snippet LANG: end -->

  readme_snippet.py README c CC INCLUDE_DIR LIBRARY   compile it as strict C99 and run it
  readme_snippet.py README python PYTHON              run it (LPM_LIBRARY and PYTHONPATH set)
  readme_snippet.py README fortran FC MODULE_DIR FORTRAN_LIBRARY LIBRARY
                                                     compile it as Fortran 2008 and run it

Exit 1 when the snippet is missing, does not compile, or its program fails.
"""
import os
import re
import subprocess
import sys
import tempfile


def snippet(readme, language):
    lines = open(readme, encoding="utf-8").read().split("\n")
    begin = re.compile(r"^<!-- snippet %s\b.*: begin -->$" % re.escape(language))
    end = "<!-- snippet %s: end -->" % language
    starts = [i for i, line in enumerate(lines) if begin.match(line)]
    if len(starts) != 1:
        sys.exit(f"{readme}: expected one '<!-- snippet {language} ...: begin -->' line, found {len(starts)}")
    try:
        stop = lines.index(end, starts[0])
    except ValueError:
        sys.exit(f"{readme}: no '{end}' after the snippet's begin line")
    block = lines[starts[0] + 1 : stop]
    if len(block) < 2 or not block[0].startswith("```") or block[-1] != "```":
        sys.exit(f"{readme}: the {language} snippet is not one fenced block between its marker lines")
    return "\n".join(block[1:-1]) + "\n"


def run(command, **options):
    print("+", " ".join(command), flush=True)
    result = subprocess.run(command, **options)
    if result.returncode != 0:
        sys.exit(f"failed ({result.returncode}): {' '.join(command)}")


def main(argv):
    if len(argv) < 3:
        sys.exit(__doc__)
    readme, language = argv[0], argv[1]
    code = snippet(readme, language)
    with tempfile.TemporaryDirectory() as work:
        if language == "c" and len(argv) == 5:
            cc, include, library = argv[2:5]
            source, program = os.path.join(work, "snippet.c"), os.path.join(work, "snippet")
            open(source, "w", encoding="utf-8").write(code)
            run([cc, "-std=c99", "-Wall", "-Wextra", "-pedantic", "-Werror", "-Wstrict-prototypes",
                 "-I" + include, source, "-o", program, library,
                 "-Wl,-rpath," + os.path.dirname(os.path.abspath(library))])
            run([program])
        elif language == "fortran" and len(argv) == 6:
            fc, modules, fortran_library, library = argv[2:6]
            source, program = os.path.join(work, "snippet.f90"), os.path.join(work, "snippet")
            open(source, "w", encoding="utf-8").write(code)
            rpath = "-Wl,-rpath," + os.path.dirname(os.path.abspath(library))
            run([fc, "-std=f2008", "-Wall", "-Wextra", "-Werror", "-I" + modules, source, "-o", program,
                 fortran_library, library, rpath])
            run([program])
        elif language == "python" and len(argv) == 3:
            source = os.path.join(work, "snippet.py")
            open(source, "w", encoding="utf-8").write(code)
            run([argv[2], source])
        else:
            sys.exit(__doc__)
    print(f"{readme}: the {language} snippet builds and runs")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
