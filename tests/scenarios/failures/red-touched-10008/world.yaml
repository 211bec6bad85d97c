# corral bench --failures: this run's robot (sim.worlds.fitted: the profile it was
# drawn with) and the bench's settings; use it as corral sim --world FILE
# (mined before #52: its contacts perfect, as every world's were then)
sim:
  perception: model
  worlds:
    fitted:
      gain_bias: 1.1093585859303658
      gain_spread: 0.05164573574513497
      slip: 0.013507470579681248
      yaw_drift_deg_s: 2.032493540885744
      latency_max_s: 0.011393955167575943
      dead_band: 0.06589435837298091
      range_noise_per_m: 0.002367612473806731
      miss: 0.07759696629041443
      false_blobs: 0.19565046452460413
      distractors: 4
      frame_drop: 0.009408547210299023
      stalls_per_min: 0.7886790812636866
      stall_max_s: 0.38898747076410073
      roll: 3.5810089364317457
      mount_pitch_deg: 0.8233370230592336
      mount_roll_deg: 1.7989154412683117
      mount_height_m: 0.0015019510978742147
      chassis_pitch_deg_per_mps2: 0.5252633749202704
      camera_latency_min_s: 0.035098577157309276
      camera_latency_max_s: 0.08382474190320369
      camera_latency_jitter_s: 0.004361443661489344
      exposure_s: 0.024028282586181046
      response_time_s: 0.18556215348661448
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
