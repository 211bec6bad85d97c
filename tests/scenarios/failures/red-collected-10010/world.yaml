# corral bench --failures: this run's robot (sim.worlds.fitted: the profile it was
# drawn with) and the bench's settings; use it as corral sim --world FILE
# (mined before #52: its contacts perfect, as every world's were then)
sim:
  perception: model
  worlds:
    fitted:
      gain_bias: 0.8697700000396373
      gain_spread: 0.13920716434225514
      slip: 0.012821305790362982
      yaw_drift_deg_s: 1.8114512454103182
      latency_max_s: 0.08934321233357839
      dead_band: 0.010298207234491432
      range_noise_per_m: 0.004133834687772599
      miss: 0.04601819400281151
      false_blobs: 0.3693586443183023
      distractors: 4
      frame_drop: 0.051021352408438705
      stalls_per_min: 3.244790178440555
      stall_max_s: 0.49725243194011465
      roll: 3.3519139687920085
      mount_pitch_deg: 2.79582370644864
      mount_roll_deg: 1.183604404330881
      mount_height_m: 0.0029098912633824916
      chassis_pitch_deg_per_mps2: 0.03833558586966579
      camera_latency_min_s: 0.07472154872445991
      camera_latency_max_s: 0.08693925378186321
      camera_latency_jitter_s: 0.00031395024036938945
      exposure_s: 0.017586121406976945
      response_time_s: 0.22644317321063642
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
