"""The assembly: the mission tree, its tick loop and settings, and all that runs them.

Here: ``mission`` (the tree), ``runner`` (one tick) and ``settings`` (loading). Below:
``run/`` the ways to run the tree, ``tools/`` the tools, ``logs/`` the logs, ``cli/`` the
command line. docs/design.md has the table of where each kind of thing lives.
"""
