# corral bench --failures: this run's robot (sim.worlds.fitted: the profile it was
# drawn with) and the bench's settings; use it as corral sim --world FILE
# (mined before #52: its contacts perfect, as every world's were then)
sim:
  perception: model
  worlds:
    fitted:
      gain_bias: 0.9561116925663193
      gain_spread: 0.006346172656300214
      slip: 0.05858705392334529
      yaw_drift_deg_s: 1.1013176031795817
      latency_max_s: 0.06691636430366489
      dead_band: 0.0513089959563464
      range_noise_per_m: 0.0007868523053228254
      miss: 0.057996363324117235
      false_blobs: 0.6506443845597052
      distractors: 3
      frame_drop: 0.008748875143831727
      stalls_per_min: 2.3946096267162775
      stall_max_s: 0.5148153378219931
      roll: 3.09467792670502
      mount_pitch_deg: 2.715871905383576
      mount_roll_deg: 0.6657252296741372
      mount_height_m: 0.017463848587895018
      chassis_pitch_deg_per_mps2: 0.09031039795765787
      camera_latency_min_s: 0.06152974144464441
      camera_latency_max_s: 0.13876588253865885
      camera_latency_jitter_s: 0.014563301614496598
      exposure_s: 0.007854736280780377
      response_time_s: 0.22023166605780264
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
