"""The behaviours' pure algorithms: functions of their inputs, no py_trees, no blackboard.

- ``order``: the route's time-cost model, the best visiting order and the rough angles;
- ``lanes``: the lane geometry of a red-ball dodge and the detour's grid search;
- ``walls``: how far the body stands off the arena's walls;
- ``fixes``: the weighted pose fit to landmarks and the drive-gain learner.

The behaviours call these and stay short; the tests check them table-style.
"""
