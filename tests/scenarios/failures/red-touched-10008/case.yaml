# a failure mined from tuning arenas (tests/test_failure_corpus.py)
class: red touched
evidence: 'during Back out 1 at 19.9 s: believed 0.04 m off it, truly 0.00 m (pose 0.04 m wrong)'
mined: corral bench --count 2000 --seed 10000 --world varied --failures DIR (seed-10008, model perception, optimal planner)
now:
  class: red touched
  evidence: 'during Check pick-up 1 at 18.5 s: believed 0.59 m off it, truly 0.01 m (pose 0.82 m wrong)'
  since: '#46 (fast and sure: a landmark fix during the second approach to ball 1 puts the pose 1 m off; #45 had fixed it)'
