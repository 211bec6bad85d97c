"""The ``corral`` command as the tests start it: this interpreter, the installed package."""

import sys

CORRAL = [sys.executable, "-m", "corral.trees.cli"]
