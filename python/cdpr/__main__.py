"""``python -m cdpr``: the command line (:mod:`cdpr.cli`)."""
from .cli import main

if __name__ == "__main__":
    raise SystemExit(main())
