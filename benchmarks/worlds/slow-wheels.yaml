# The varied family with slow wheels: a response of 0.30-0.35 s drawn per run (varied draws
# 0.10-0.35 s). Everything else as varied. Use: corral bench --world varied --config
# benchmarks/worlds/slow-wheels.yaml; add --config of a calibrated drive (slow-wheels-
# calibrated.yaml) to see the controller told what its wheels are.
sim:
  world: varied
  worlds:
    varied:
      low:
        response_time_s: 0.30
      high:
        response_time_s: 0.35
