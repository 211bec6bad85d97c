"""Where the tests' own files are, whichever folder a test sits in."""

from pathlib import Path

TESTS = Path(__file__).resolve().parent
ROOT = TESTS.parent  # the repository
SCENARIOS = TESTS / "scenarios"
