# The slow-wheels family (slow-wheels.yaml) with the controller told its wheels, as
# corral calibrate-drive measures them: a response of 0.325 s (the family's middle; the
# command latency stays the default's 0.03 s, about the family's mean). Paired against
# slow-wheels.yaml alone: corral bench --world varied --config benchmarks/worlds/slow-wheels.yaml
# --failures DIR, then corral bench --config benchmarks/worlds/slow-wheels-calibrated.yaml
# --compare DIR/runs.json.
sim:
  world: varied
  worlds:
    varied:
      low:
        response_time_s: 0.30
      high:
        response_time_s: 0.35
behaviours:
  drive:
    response_time_s: 0.325
