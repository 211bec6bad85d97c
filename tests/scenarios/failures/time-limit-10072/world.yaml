# corral bench --failures: this run's robot (sim.worlds.fitted: the profile it was
# drawn with) and the bench's settings; use it as corral sim --world FILE
# (mined before #52: its contacts perfect, as every world's were then)
sim:
  perception: model
  worlds:
    fitted:
      gain_bias: 1.1209521756415644
      gain_spread: 0.03388576371024796
      slip: 0.0762822772617468
      yaw_drift_deg_s: 2.8543123454078785
      latency_max_s: 0.06428172789488676
      dead_band: 0.07931606488181286
      range_noise_per_m: 0.005485040836439177
      miss: 0.11332742536518815
      false_blobs: 0.1154765787366988
      distractors: 4
      frame_drop: 0.0438572604031705
      stalls_per_min: 3.031748476912747
      stall_max_s: 0.35628335626116203
      roll: 3.010161986087797
      mount_pitch_deg: 0.5695290414888883
      mount_roll_deg: 1.2931341034102255
      mount_height_m: 0.005500526387920424
      chassis_pitch_deg_per_mps2: 0.13531546549405973
      camera_latency_min_s: 0.07161281956482374
      camera_latency_max_s: 0.0793782708233688
      camera_latency_jitter_s: 0.0031741125975797567
      exposure_s: 0.01069411529798959
      response_time_s: 0.18154970533125736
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
