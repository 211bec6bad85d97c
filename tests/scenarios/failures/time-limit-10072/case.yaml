# a failure mined from tuning arenas (tests/test_failure_corpus.py)
class: time limit
evidence: '100.2 s of 120 in squaring up; at the end AlignToGoal: ''one green ball'' (0 of 3 delivered)'
mined: corral bench --count 2000 --seed 10000 --world varied --failures DIR (seed-10072, model perception, optimal planner)
fixed: '#40 (closed loop on its own motion)'
