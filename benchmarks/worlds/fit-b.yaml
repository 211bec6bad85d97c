# fit-b: a quick camera and a clean floor; a weak turn; the bracket bent down.
# A world that is none of the named ones, for benchmarks/bench_fit_world.py: the fit is never told it.
# Unlike the realistic world in: camera_latency_*, frame_drop, miss, false_blobs, gain_*, mount_*, range_noise_per_m, slip, dead_band
# (slip and dead band are not fitted: the fit keeps realistic's).
# Use: corral bench --world benchmarks/worlds/fit-b.yaml
sim:
  world: fitted
  worlds:
    fitted:
      gain_bias: 1.0
      gain_spread: 0.0
      slip: 0.04
      yaw_drift_deg_s: 1.5
      latency_max_s: 0.06
      dead_band: 0.02
      range_noise_per_m: 0.003
      miss: 0.03
      false_blobs: 0.2
      distractors: 2
      frame_drop: 0.02
      stalls_per_min: 2.0
      stall_max_s: 0.5
      roll: 2.0
      mount_pitch_deg: 0.0
      mount_roll_deg: 0.0
      mount_height_m: 0.0
      chassis_pitch_deg_per_mps2: 0.3
      camera_latency_min_s: 0.03
      camera_latency_max_s: 0.03
      camera_latency_jitter_s: 0.005
      exposure_s: 0.01
      response_time_s: 0.0
      gain_forward: 0.92
      gain_lateral: 1.05
      gain_turn: 0.88
      mount_pitch_offset_deg: -1.5
      mount_roll_offset_deg: 0.0
      mount_height_offset_m: 0.0
