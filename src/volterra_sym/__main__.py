"""``python -m volterra_sym ...``: the same command line as ``volterra-sym``."""

import sys

from ._cli import main

sys.exit(main())
