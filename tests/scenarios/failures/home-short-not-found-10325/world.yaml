# corral bench --failures: this run's robot (sim.worlds.fitted: the profile it was
# drawn with) and the bench's settings; use it as corral sim --world FILE
# (mined before #52: its contacts perfect, as every world's were then)
sim:
  perception: model
  worlds:
    fitted:
      gain_bias: 1.077493706798836
      gain_spread: 0.04990992857467478
      slip: 0.03918813057824475
      yaw_drift_deg_s: 0.9364362524155619
      latency_max_s: 0.07175095800283908
      dead_band: 0.07998409500505214
      range_noise_per_m: 0.0026137328989993326
      miss: 0.023712750345691938
      false_blobs: 0.31732539628507717
      distractors: 4
      frame_drop: 0.06787150076628973
      stalls_per_min: 1.331351880557603
      stall_max_s: 0.5599193878946189
      roll: 3.0541365485817824
      mount_pitch_deg: 2.734031575943897
      mount_roll_deg: 0.19882216080446868
      mount_height_m: 0.004666183122887107
      chassis_pitch_deg_per_mps2: 0.18598921885217307
      camera_latency_min_s: 0.033582082354423524
      camera_latency_max_s: 0.1408019440892786
      camera_latency_jitter_s: 0.0006783268708187551
      exposure_s: 0.0032555821624365767
      response_time_s: 0.24798603727409738
      gain_forward: 1.0
      gain_lateral: 1.0
      gain_turn: 1.0
      mount_pitch_offset_deg: 0.0
      mount_roll_offset_deg: 0.0
      mount_height_offset_m: 0.0
      refuse_slow: 0.0
      refuse_above_mps: 0.0
      refuse_per_mps: 0.0
      refuse_edge: 0.0
      bounce: 0.0
      lift_travel_s: 0.0
      roller_travel_s: 0.0
      roll_time_s: 0.0
      roll_max_mps: 0.0
      knock: 0.0
      release_interval_s: 0.0
      release_spill: 0.0
planner:
  mode: optimal
