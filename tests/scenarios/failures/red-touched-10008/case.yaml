# a failure mined from tuning arenas (tests/test_failure_corpus.py)
class: red touched
evidence: 'during Back out 1 at 19.9 s: believed 0.04 m off it, truly 0.00 m (pose 0.04 m wrong)'
mined: corral bench --count 2000 --seed 10000 --world varied --failures DIR (seed-10008, model perception, optimal planner)
now:
  class: red touched
  evidence: 'during TrackBlue 1 (changed by Keep off the walls) at 16.5 s: believed 0.42 m off it, truly 0.01 m (pose 0.46 m wrong)'
  since: '#44 (made right: the filter, one account of the lag, filters that compose)'
fixed: '#45 (the ball model: the red balls kept as the model''s, the push aimed at the model''s ball)'
