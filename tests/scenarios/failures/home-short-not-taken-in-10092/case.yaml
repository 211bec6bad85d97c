# a failure mined from tuning arenas (tests/test_failure_corpus.py)
class: 'home short: not taken in'
evidence: 'blue ball 3: the push from 11.9 s ended at 14.3 s with it -7 cm ahead of the mouth, +31 cm aside (the mouth takes ±10 cm; pushed 0.55 m by its pose, 0.57 m truly); the robot believed it held 3'
mined: corral bench --count 2000 --seed 10000 --world varied --failures DIR (seed-10092, model perception, optimal planner, at 344f930)
fixed: '#45 (the ball model)'
