# corral bench --failures: this run's robot (sim.worlds.fitted: the profile it was
# drawn with) and the bench's settings; use it as corral sim --world FILE
# (mined before #52: its contacts perfect, as every world's were then)
sim:
  perception: model
  worlds:
    fitted:
      gain_bias: 0.9540563756151847
      gain_spread: 0.0524518526239113
      slip: 0.06513254043983453
      yaw_drift_deg_s: 0.7667399392174378
      latency_max_s: 0.024636293550151418
      dead_band: 0.045373635104743675
      range_noise_per_m: 0.0014656191088846056
      miss: 0.09332755862691651
      false_blobs: 0.6810461358190745
      distractors: 0
      frame_drop: 0.06170323669566372
      stalls_per_min: 0.6131006332909514
      stall_max_s: 0.5646516267922976
      roll: 3.536472651585529
      mount_pitch_deg: 0.874008563832264
      mount_roll_deg: 1.6073986537205467
      mount_height_m: 0.009378773551664728
      chassis_pitch_deg_per_mps2: 0.30040311399115993
      camera_latency_min_s: 0.06140486001841004
      camera_latency_max_s: 0.08938436301812418
      camera_latency_jitter_s: 0.00981679731454154
      exposure_s: 0.014900871352329008
      response_time_s: 0.3137765231864448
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
