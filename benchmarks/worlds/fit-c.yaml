# fit-c: a busy room and a tired battery: a late, lossy camera, weak wheels, more drift.
# A world that is none of the named ones, for benchmarks/bench_fit_world.py: the fit is never told it.
# Unlike the realistic world in: camera_latency_*, frame_drop, miss, false_blobs, gain_*, mount_*, range_noise_per_m, slip, dead_band, yaw_drift_deg_s
# (slip and dead band are not fitted: the fit keeps realistic's).
# Use: corral bench --world benchmarks/worlds/fit-c.yaml
sim:
  world: fitted
  worlds:
    fitted:
      gain_bias: 1.0
      gain_spread: 0.0
      slip: 0.08
      yaw_drift_deg_s: 2.5
      latency_max_s: 0.06
      dead_band: 0.05
      range_noise_per_m: 0.008
      miss: 0.15
      false_blobs: 1.0
      distractors: 2
      frame_drop: 0.1
      stalls_per_min: 2.0
      stall_max_s: 0.5
      roll: 2.0
      mount_pitch_deg: 0.0
      mount_roll_deg: 0.0
      mount_height_m: 0.0
      chassis_pitch_deg_per_mps2: 0.3
      camera_latency_min_s: 0.14
      camera_latency_max_s: 0.14
      camera_latency_jitter_s: 0.02
      exposure_s: 0.01
      response_time_s: 0.0
      gain_forward: 0.85
      gain_lateral: 0.85
      gain_turn: 0.9
      mount_pitch_offset_deg: 1.0
      mount_roll_offset_deg: 0.0
      mount_height_offset_m: 0.0
