# a failure mined from tuning arenas (tests/test_failure_corpus.py)
class: 'home short: not taken in'
evidence: blue ball 2 brushed at 13.8 s during Rotate home, not a push; never taken in; the robot believed it held 3
mined: corral bench --count 1 --seed 10002 --world varied --failures DIR (seed-10002, model perception, optimal planner), main's controller (75a72d7) in #52's simulator
# The roller refused blue ball 2 (met at 0.5 m/s), knocking it just ahead of the mouth,
# where the camera cannot see; the model's take-in counted it held, and the turn home
# brushed it aside. Since #52 the push meets balls at the speed the roller is believed to
# take, and a pick-up it is not sure of is looked at.
fixed: '#52 (a pick-up believed on evidence, the roller learned)'
