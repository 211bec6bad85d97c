# A search space for `corral tune --space docs/tune-space.yaml`: config keys (dotted, as in
# config/default.yaml) and their ranges. {low, high} draws a float; add `step: x` for a
# grid, `log: true` for a log scale, `int: true` for a whole number; {choices: [...]} picks
# one. Every edge is checked against the config before the study starts.
#
# These are the speeds and margins the speed work (#23) left in config: how fast the robot
# drives where nothing needs it slow, and how much room it leaves red balls and walls.
behaviours.track.far_m: {low: 0.7, high: 1.5}              # m: beyond, the wide band
behaviours.track.near_m: {low: 0.55, high: 0.7}            # m: the forced push from here
behaviours.track.max_lateral: {low: 0.3, high: 1.0}        # fraction: the sideways correction
behaviours.track.turn_gain: {low: 0.0, high: 3.0}          # 1/rad: the approach's curve
behaviours.track.push_past_m: {low: 0.02, high: 0.10}      # m: the push ends this far past
behaviours.rotate.translate_standoff_m: {low: 0.5, high: 1.6}  # m
behaviours.rotate.translate_clear_m: {low: 0.25, high: 0.5}    # m: room the line leaves
behaviours.avoid.trigger_m: {low: 0.7, high: 1.1}          # m: a red ball this near starts a dodge
behaviours.avoid.band_m: {low: 0.2, high: 0.32}            # m: ... within this lateral band
behaviours.avoid.slow_forward: {low: 0.35, high: 0.7}      # fraction: near a red ball ahead
behaviours.avoid.far_lateral: {low: 0.4, high: 0.8}        # fraction: the dodge's sideways speed
behaviours.align.far_m: {low: 0.9, high: 1.6}              # m: the home phase ends here
behaviours.align.handoff_m: {low: 0.6, high: 1.0}          # m: the final approach from here
behaviours.align.max_turn: {low: 0.3, high: 0.8}           # fraction
behaviours.arena.wall_margin_m: {low: 0.04, high: 0.12}    # m: the body keeps this off walls
