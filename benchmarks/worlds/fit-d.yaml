# fit-d: issue #51's robot: every drive gain 8 % low, each axis drawn within ±20 % of that per
# run, and wheels slower to respond than the calibration's 0.15 s.
# A world that is none of the named ones, for benchmarks/bench_fit_world.py: the fit is never told it.
# Unlike the realistic world in: gain_bias, gain_spread, response_time_s.
# Use: corral bench --world benchmarks/worlds/fit-d.yaml
sim:
  world: fitted
  worlds:
    fitted:
      gain_bias: 0.92
      gain_spread: 0.2
      slip: 0.05
      yaw_drift_deg_s: 1.5
      latency_max_s: 0.06
      dead_band: 0.03
      range_noise_per_m: 0.004
      miss: 0.05
      false_blobs: 0.3
      distractors: 2
      frame_drop: 0.03
      stalls_per_min: 2.0
      stall_max_s: 0.5
      roll: 2.0
      mount_pitch_deg: 1.5
      mount_roll_deg: 1.0
      mount_height_m: 0.01
      chassis_pitch_deg_per_mps2: 0.3
      camera_latency_min_s: 0.04
      camera_latency_max_s: 0.08
      camera_latency_jitter_s: 0.008
      exposure_s: 0.010
      response_time_s: 0.25
      gain_forward: 1.0
      gain_lateral: 1.0
      gain_turn: 1.0
      mount_pitch_offset_deg: 0.0
      mount_roll_offset_deg: 0.0
      mount_height_offset_m: 0.0
