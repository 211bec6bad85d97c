# a failure mined from tuning arenas (tests/test_failure_corpus.py)
class: 'home short: lost after'
evidence: blue ball 1 taken in at 21.0 s, dropped at (0.30, -0.00) at 29.6 s, outside the basket
mined: corral bench --count 2000 --seed 10000 --world varied --failures DIR (seed-10139, model perception, optimal planner)
fixed: '#40 (closed loop on its own motion)'
