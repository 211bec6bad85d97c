"""What every benchmark judges by: each goal checked where its figure is printed.

A benchmark that prints a goal must fail when the goal is missed, or its runs disagree:
``Goals.check`` records each one and says ``met`` or ``MISSED`` for the printed line, and
``Goals.exit`` ends the script with 1 if any was missed.
"""

from __future__ import annotations

import sys


class Goals:
    """The goals one benchmark measured, and the exit code they give."""

    def __init__(self, name: str) -> None:
        self.name = name
        self.checked: list[tuple[str, bool]] = []

    def check(self, met: bool, goal: str) -> str:
        """Records ``goal`` as met or not; ``met`` or ``MISSED``, for the printed line."""
        self.checked.append((goal, bool(met)))
        return "met" if met else "MISSED"

    @property
    def missed(self) -> list[str]:
        """The goals not met, in the order checked."""
        return [goal for goal, met in self.checked if not met]

    def exit(self) -> None:
        """Prints the verdict and exits: 0 when every goal was met, else 1."""
        missed = self.missed
        print(f"{self.name}: {len(self.checked) - len(missed)} of {len(self.checked)} goals met"
              + (f"; MISSED: {'; '.join(missed)}" if missed else ""))
        sys.exit(1 if missed or not self.checked else 0)
