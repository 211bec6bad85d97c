# a failure mined from tuning arenas (tests/test_failure_corpus.py)
class: 'home short: not taken in'
evidence: 'blue ball 1: the push from 10.9 s ended at 11.8 s with it -5 cm ahead of the mouth, +20 cm aside (the mouth takes ±10 cm; pushed 0.42 m by its pose, 0.36 m truly); the robot believed it held 2'
mined: corral bench --count 2000 --seed 10000 --world varied --failures DIR (seed-10013, model perception, optimal planner)
fixed: '#40 (closed loop on its own motion)'
