"""``python -m cdpr.design SPEC.toml ...``: the sweep command."""

import sys

from .cli import main

sys.exit(main())
