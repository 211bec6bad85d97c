"""The logs: what a run writes, and reading it back.

``ticklog`` (the tick's record), ``runlog`` (run.mcap and the live view), ``reader`` (a log
read back and checked), ``snapshot`` (one moment as a picture).
"""
