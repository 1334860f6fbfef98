"""`python -m vecfx.cli`, the same as the `vecfx` command."""

import sys

from . import main

sys.exit(main())
