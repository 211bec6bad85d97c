# a failure mined from tuning arenas (tests/test_failure_corpus.py)
class: gave up
evidence: SearchGoal failed at 46.6 s after 'searched 400°' (0 of 3 delivered)
mined: corral bench --count 2000 --seed 10000 --world varied --failures DIR (seed-11453, model perception, optimal planner)
fixed: '#40 (closed loop on its own motion)'
