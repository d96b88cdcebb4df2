"""What the Python example hosts share: their command line (one OUTPUT_FILE, --help, and
--list-parameters as every example program answers it)."""
import argparse
import sys


def run(doc, main):
    """Parses the command line by the host's docstring `doc` (its text before "Usage:" is the
    description) and calls main(OUTPUT_FILE); --list-parameters lists the scene parameters."""
    parser = argparse.ArgumentParser(description=doc.split("\nUsage:")[0],
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("output", metavar="OUTPUT_FILE", help="where the two fields go")
    parser.add_argument("--list-parameters", action="store_true",
                        help="list every scene parameter the library knows, then exit")
    if "--list-parameters" in sys.argv[1:]:  # before parsing: OUTPUT_FILE is not needed then
        import lpm
        lpm.print_parameters()
        sys.exit(0)
    main(parser.parse_args().output)
