# a failure mined from tuning arenas (tests/test_failure_corpus.py)
class: wall hit
evidence: '7 hits, the first during FollowRoute 3 (changed by Slow near red balls) at 16.6 s: believed 0.46 m from the wall (pose 0.51 m wrong)'
mined: corral bench --count 2000 --seed 10000 --world varied --failures DIR (seed-10003, model perception, optimal planner)
fixed: '#40 (closed loop on its own motion)'
