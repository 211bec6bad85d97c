# a failure mined from tuning arenas (tests/test_failure_corpus.py)
class: 'home short: not found'
evidence: 'blue ball 2 at (4.31, 0.34) never reached (nearest 0.05 m); the robot believed it held 2'
mined: corral bench --count 2000 --seed 10000 --world varied --failures DIR (seed-10325, model perception, optimal planner, at 344f930)
fixed: '#45 (the ball model)'
