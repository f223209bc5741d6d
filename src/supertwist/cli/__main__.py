"""``python -m supertwist.cli``: the ``supertwist`` command."""

import sys

from . import main

sys.exit(main())
