# A calibration corner: all three drive gains × 1.15, no other fault (the ideal world's
# camera and floor). Use: corral bench --config benchmarks/worlds/gain-high.yaml
sim:
  world: realistic
  worlds:
    realistic:
      gain_bias: 1.15
      gain_spread: 0.0
      slip: 0.0
      yaw_drift_deg_s: 0.0
      latency_max_s: 0.0
      dead_band: 0.0
      range_noise_per_m: 0.0
      miss: 0.0
      false_blobs: 0.0
      distractors: 0
      frame_drop: 0.0
      stalls_per_min: 0.0
      stall_max_s: 0.0
      roll: 0.0
      mount_pitch_deg: 0.0
      mount_roll_deg: 0.0
      mount_height_m: 0.0
      chassis_pitch_deg_per_mps2: 0.0
      camera_latency_min_s: 0.0
      camera_latency_max_s: 0.0
      camera_latency_jitter_s: 0.0
      exposure_s: 0.0
