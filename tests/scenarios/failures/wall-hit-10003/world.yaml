# corral bench --failures: this run's robot (sim.worlds.fitted: the profile it was
# drawn with) and the bench's settings; use it as corral sim --world FILE
# (mined before #52: its contacts perfect, as every world's were then)
sim:
  perception: model
  worlds:
    fitted:
      gain_bias: 0.8529480779323863
      gain_spread: 0.1411077011402574
      slip: 0.06166484104307397
      yaw_drift_deg_s: 2.9105972102060162
      latency_max_s: 0.06420635157977007
      dead_band: 0.009350631001520986
      range_noise_per_m: 0.004728625451623957
      miss: 0.038290534306812105
      false_blobs: 0.6710396566871949
      distractors: 4
      frame_drop: 0.06123207818660153
      stalls_per_min: 2.26121241374149
      stall_max_s: 0.2877812739375251
      roll: 3.3620295207544193
      mount_pitch_deg: 2.8651717289950867
      mount_roll_deg: 0.2180093513588146
      mount_height_m: 0.0053595276071073525
      chassis_pitch_deg_per_mps2: 0.5309297148367952
      camera_latency_min_s: 0.06175530337981949
      camera_latency_max_s: 0.10421897956235024
      camera_latency_jitter_s: 0.01635600029883917
      exposure_s: 0.012547659510013815
      response_time_s: 0.31382918474805593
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
