# corral tune: study 'corral', best of 50 trials (trial 26, objective 23.738)
behaviours:
  track:
    far_m: 0.9087651090091127
    near_m: 0.6621546776644844
    max_lateral: 0.7779597473503816
    turn_gain: 2.0164057943817126
    push_past_m: 0.06708405464136995
  rotate:
    translate_standoff_m: 1.3952585556785202
    translate_clear_m: 0.31241456302133197
  avoid:
    trigger_m: 0.9871811329372223
    band_m: 0.2895837474354076
    slow_forward: 0.666571918344426
    far_lateral: 0.7451232511362648
  align:
    far_m: 0.9881339745298464
    handoff_m: 0.8599590617858117
    max_turn: 0.7599836902560497
  arena:
    wall_margin_m: 0.08493214802462037
