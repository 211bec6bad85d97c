# a failure mined from tuning arenas (tests/test_failure_corpus.py)
class: 'home short: not found'
evidence: blue ball 2 at (3.60, 0.01) never reached (nearest 0.03 m); the robot believed it held 2
mined: corral bench --count 2000 --seed 10000 --world varied --failures DIR (seed-10070, model perception, optimal planner)
fixed: '#40 (closed loop on its own motion)'
