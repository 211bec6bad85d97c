"""The mission tree and the ways to run it: sim, bench, robot, check, teleop, the CLI."""
