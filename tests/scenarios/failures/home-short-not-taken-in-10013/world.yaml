# corral bench --failures: this run's robot (sim.worlds.fitted: the profile it was
# drawn with) and the bench's settings; use it as corral sim --world FILE
# (mined before #52: its contacts perfect, as every world's were then)
sim:
  perception: model
  worlds:
    fitted:
      gain_bias: 1.1154222080095963
      gain_spread: 0.02669800249705216
      slip: 0.09749875342707516
      yaw_drift_deg_s: 1.6778529297523974
      latency_max_s: 0.11181531604150688
      dead_band: 0.03111341555180937
      range_noise_per_m: 0.00011933794071877291
      miss: 0.036964734824390916
      false_blobs: 0.06577887191030474
      distractors: 4
      frame_drop: 0.020485271136620763
      stalls_per_min: 0.9613854053414879
      stall_max_s: 0.27975274731522665
      roll: 1.6190882286434762
      mount_pitch_deg: 1.2795138376787185
      mount_roll_deg: 1.562354912025263
      mount_height_m: 0.01110944860155049
      chassis_pitch_deg_per_mps2: 0.10117666099799989
      camera_latency_min_s: 0.037037256650319726
      camera_latency_max_s: 0.09692507681273832
      camera_latency_jitter_s: 0.01662104903845885
      exposure_s: 0.007261665721156125
      response_time_s: 0.2466034925498979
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
