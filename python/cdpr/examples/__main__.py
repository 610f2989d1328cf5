"""python -m cdpr.examples [FOLDER]: lists the example files with their paths, or copies them
into FOLDER."""

import sys

from . import copy, names, path


def main(argv=None) -> int:
    args = sys.argv[1:] if argv is None else list(argv)
    if args in (["-h"], ["--help"]):
        print(__doc__.strip())
        return 0
    if len(args) > 1:
        print("usage: python -m cdpr.examples [FOLDER]", file=sys.stderr)
        return 2
    if args:
        folder = copy(args[0])
        print(f"{len(names())} example files in {folder}")
        return 0
    for name in names():
        print(path(name))
    return 0


if __name__ == "__main__":
    sys.exit(main())
