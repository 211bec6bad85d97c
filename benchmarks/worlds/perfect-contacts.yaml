# perfect-contacts: today's realistic robot and camera with the perfect contacts of before #52:
# the roller takes in every ball it covers, at any speed; the lift and roller move at once; the
# floor is the simulator's own; balls pass through each other; released balls leave at once.
# Its roller measured as such (behaviours.intake.prior_taken: every band 0.99, ten pushes each),
# as a user of that robot would set it. For #52's goal: no slower, no less sure, than before.
# Use: corral bench --world benchmarks/worlds/perfect-contacts.yaml
sim:
  world: fitted
  worlds:
    fitted:
      gain_bias: 1.0
      gain_spread: 0.15
      slip: 0.05
      yaw_drift_deg_s: 1.5
      latency_max_s: 0.06
      dead_band: 0.03
      range_noise_per_m: 0.004
      miss: 0.05
      false_blobs: 0.3
      distractors: 2
      frame_drop: 0.03
      stalls_per_min: 2.0
      stall_max_s: 0.5
      roll: 2.0
      mount_pitch_deg: 1.5
      mount_roll_deg: 1.0
      mount_height_m: 0.01
      chassis_pitch_deg_per_mps2: 0.3
      camera_latency_min_s: 0.04
      camera_latency_max_s: 0.08
      camera_latency_jitter_s: 0.008
      exposure_s: 0.01
      response_time_s: 0.0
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
behaviours:
  intake:
    prior_taken: [0.99, 0.99, 0.99, 0.99, 0.99]
    prior_weight: [10.0, 10.0, 10.0, 10.0, 10.0]
