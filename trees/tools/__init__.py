"""The tools: what measures, checks, tunes or explains the robot, built on the tree.

``bench`` and ``tune`` (their Ray tasks in ``distributed``), ``check``, ``calibrate_drive``,
``replay`` and ``fit_world``.
"""
