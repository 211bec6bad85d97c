"""``python -m corral.trees.cli``: the ``corral`` command without its installed script."""

import sys

from corral.trees.cli import main

sys.exit(main())
