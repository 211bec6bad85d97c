# corral bench --failures: this run's robot (sim.worlds.fitted: the profile it was
# drawn with) and the bench's settings; use it as corral sim --world FILE
# (mined before #52: its contacts perfect, as every world's were then)
sim:
  perception: model
  worlds:
    fitted:
      gain_bias: 0.8888505937904152
      gain_spread: 0.10894874782186016
      slip: 0.08073267422146825
      yaw_drift_deg_s: 2.4424680397800835
      latency_max_s: 0.07373447697908919
      dead_band: 0.04359180463697718
      range_noise_per_m: 0.004821782022395453
      miss: 0.11027708877220638
      false_blobs: 0.0956044272720912
      distractors: 0
      frame_drop: 0.03775387838391414
      stalls_per_min: 0.6133459232077509
      stall_max_s: 0.3832919597420912
      roll: 1.8602878278585693
      mount_pitch_deg: 0.7223632836055696
      mount_roll_deg: 0.8058571724544197
      mount_height_m: 0.014098310306245898
      chassis_pitch_deg_per_mps2: 0.41693931106711907
      camera_latency_min_s: 0.057524520768160545
      camera_latency_max_s: 0.11783045576139915
      camera_latency_jitter_s: 0.0011506793520582347
      exposure_s: 0.008464738326792258
      response_time_s: 0.3401452406237745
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
