"""The ways to run it: the robot's loop, the embedded world, and driving by hand.

``robot`` (``corral run``), ``simulate`` (``corral sim``), ``teleop`` (``corral teleop``).
"""
