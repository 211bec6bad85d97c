# corral bench --failures: this run's robot (sim.worlds.fitted: the profile it was
# drawn with) and the bench's settings; use it as corral sim --world FILE
# (mined before #52: its contacts perfect, as every world's were then)
sim:
  perception: model
  worlds:
    fitted:
      gain_bias: 0.9439507410544867
      gain_spread: 0.045188850595037126
      slip: 0.006530303196521415
      yaw_drift_deg_s: 0.8728602836509852
      latency_max_s: 0.11398393840403992
      dead_band: 0.06913926713192031
      range_noise_per_m: 0.0020093754907098385
      miss: 0.07477374508832225
      false_blobs: 0.0046878580443632245
      distractors: 2
      frame_drop: 0.054901140804941864
      stalls_per_min: 2.3334278055901514
      stall_max_s: 0.39059706611603917
      roll: 2.706994702235673
      mount_pitch_deg: 0.4749802639622229
      mount_roll_deg: 0.4988276811656027
      mount_height_m: 0.004304493846795741
      chassis_pitch_deg_per_mps2: 0.08682258959425333
      camera_latency_min_s: 0.08631334416742421
      camera_latency_max_s: 0.1292143328470166
      camera_latency_jitter_s: 0.002814912056828396
      exposure_s: 0.008665000689790295
      response_time_s: 0.34053627625155714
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
