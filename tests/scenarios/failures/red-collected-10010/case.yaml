# a failure mined from tuning arenas (tests/test_failure_corpus.py)
class: red collected
evidence: during FollowRoute 3 (changed by Slow near red balls) at 12.6 s, at (3.40, 0.15) (pose 0.28 m wrong)
mined: corral bench --count 2000 --seed 10000 --world varied --failures DIR (seed-10010, model perception, optimal planner)
fixed: '#40 (closed loop on its own motion)'
