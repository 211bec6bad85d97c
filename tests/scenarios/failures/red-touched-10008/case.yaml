# a failure mined from tuning arenas (tests/test_failure_corpus.py)
class: red touched
evidence: 'during Back out 1 at 19.9 s: believed 0.04 m off it, truly 0.00 m (pose 0.04 m wrong)'
mined: corral bench --count 2000 --seed 10000 --world varied --failures DIR (seed-10008, model perception, optimal planner)
# #46 broke it again: a landmark fix during the second approach to ball 1 put the pose 1 m
# off, and Check pick-up 1 backed into a red ball (pose 0.82 m wrong). Since #51 it
# succeeds, in 59.3 s, because the rough turns now stop by the loop's delay as well
# (Odometry.coast): the turns end elsewhere and that fix is not made. The wrong landmark
# fix itself is not mended: the case stays to show it if it comes back.
# #52 broke it again: the roller not yet measured, its first pick-up is looked at, and
# Check pick-up 1 backs into a red ball at 24.0 s with the pose 0.37 m wrong (the same
# wrong landmark fix). Not fixed: the wrong fix is the defect, and it is not mended.
now:
  class: red touched
  evidence: 'during Check pick-up 1 at 24.0 s: believed 0.40 m off it, truly 0.01 m (pose 0.37 m wrong)'
