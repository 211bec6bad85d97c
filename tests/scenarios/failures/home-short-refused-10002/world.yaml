# corral bench --failures: this run's robot (sim.worlds.fitted: the profile it was
# drawn with) and the bench's settings; use it as corral sim --world FILE
sim:
  perception: model
  worlds:
    fitted:
      gain_bias: 0.9393925255699717
      gain_spread: 0.002467748035116124
      slip: 0.04781018072312809
      yaw_drift_deg_s: 0.24463407831074002
      latency_max_s: 0.11239989948978367
      dead_band: 0.00481068702667395
      range_noise_per_m: 0.006403969705472596
      miss: 0.10872436305902405
      false_blobs: 0.37727453565265023
      distractors: 0
      frame_drop: 0.0061950305800330605
      stalls_per_min: 2.85676444342935
      stall_max_s: 0.34103727641746
      roll: 2.5514459778865013
      mount_pitch_deg: 0.6150125089613729
      mount_roll_deg: 0.5405183021692472
      mount_height_m: 0.013572462222092591
      chassis_pitch_deg_per_mps2: 0.581226025340527
      camera_latency_min_s: 0.0855653966304216
      camera_latency_max_s: 0.08608816458719953
      camera_latency_jitter_s: 0.003325403957652926
      exposure_s: 0.016174371133191336
      response_time_s: 0.3159664305349454
      gain_forward: 1.0
      gain_lateral: 1.0
      gain_turn: 1.0
      mount_pitch_offset_deg: 0.0
      mount_roll_offset_deg: 0.0
      mount_height_offset_m: 0.0
      refuse_slow: 0.05795170602460827
      refuse_above_mps: 0.21932712745104377
      refuse_per_mps: 0.4735749747576421
      refuse_edge: 0.11684936002280148
      bounce: 0.10809386364645307
      lift_travel_s: 0.327909696543063
      roller_travel_s: 0.16455553849712676
      roll_time_s: 0.3282612628918844
      roll_max_mps: 0.5512902955934389
      knock: 0.33551431107698537
      release_interval_s: 0.26972678984342735
      release_spill: 0.011299140684854743
planner:
  mode: optimal
