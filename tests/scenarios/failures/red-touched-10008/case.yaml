# a failure mined from tuning arenas (tests/test_failure_corpus.py)
class: red touched
evidence: 'during Back out 1 at 19.9 s: believed 0.04 m off it, truly 0.00 m (pose 0.04 m wrong)'
mined: corral bench --count 2000 --seed 10000 --world varied --failures DIR (seed-10008, model perception, optimal planner)
# #46 broke it again: a landmark fix during the second approach to ball 1 put the pose 1 m
# off, and Check pick-up 1 backed into a red ball (pose 0.82 m wrong). Since #51 it
# succeeds, in 59.3 s, because the rough turns now stop by the loop's delay as well
# (Odometry.coast): the turns end elsewhere and that fix is not made. The wrong landmark
# fix itself is not mended: the case stays to show it if it comes back.
# #52 broke it for a while (Check pick-up backed into a red ball on the same wrong
# landmark fix); since a take-in is refuted only by a trusted new ball it succeeds again,
# in 82.1 s. The wrong landmark fix itself is not mended.
fixed: '#51, and again #52 (a changed way, not the wrong fix mended)'
