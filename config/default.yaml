# corral — every tunable of the system, with its unit. `--config FILE` overlays a file of
# the same shape; an unknown key, a wrong type or an out-of-range value stops start-up.
# Inside the code all is SI (m, s, rad); degrees appear only in keys ending in _deg.

camera:                       # Intel RealSense colour stream and its mounting on the robot
  width: 1280                 # colour image width, px
  height: 720                 # colour image height, px
  fps: 30                     # frame rate, frames/s
  fx: 927.0                   # focal length along x, px
  fy: 927.0                   # focal length along y, px
  cx: 661.0                   # principal point x, px
  cy: 363.0                   # principal point y, px
  depth_scale_m: 0.001        # metres per Z16 depth unit, m
  mount_forward_m: 0.15       # camera ahead of the robot's centre of rotation, m
  mount_left_m: 0.0           # camera left of the centreline, m
  mount_height_m: 0.30        # camera above the floor, m
  pitch_deg: 18.0             # camera tilted down from horizontal, deg
  roll_deg: 0.0               # camera rolled about the robot's forward axis, + lifts its left side, deg

detector:                     # ball detection on RGB-D frames (2019 field thresholds)
  blue: {h_min: 100, h_max: 121, s_min: 126, s_max: 255, v_min: 60, v_max: 255}   # HSV, OpenCV units
  red: {h_min: 169, h_max: 8, s_min: 134, s_max: 255, v_min: 106, v_max: 255}     # HSV; H wraps 169-180-8
  green: {h_min: 43, h_max: 96, s_min: 97, s_max: 255, v_min: 66, v_max: 146}     # HSV, OpenCV units
  ball_diameter_m: 0.072      # ball diameter, m
  downscale: 2                # colour is segmented at 1/downscale resolution, factor
  morph_kernel_px: 3          # opening kernel that removes speckle from the masks, px (0 = off)
  min_radius_px: 5.0          # smallest blob radius kept, full-resolution px
  min_range_m: 0.25           # drop detections whose depth is nearer, m
  max_range_m: 5.0            # drop detections whose depth is farther, m
  blue_min_range_m: 0.32      # drop blue nearer than this (ball under the roller or its reflection), m
  depth_window: 0.9           # depth is read in a square inside this fraction of the blob radius
  min_depth_pixels: 4         # fewer valid depth pixels than this: no depth, no detection, count
  min_size_ratio: 0.6         # blob radius / radius its depth implies below this: false blob
  max_size_ratio: 3.0         # ... above this: false blob
  hidden_ratio: 1.3           # blue ratio above this: two balls in line, one hiding the other
  floor_tolerance_m: 0.08     # a ball's centre lies one radius above the floor, within this (else not a ball), m
  white_balance: [1.0, 1.0, 1.0]  # gains on blue, green, red before the thresholds (corral calibrate fits them to the room's light), factor
  min_fill: 0.6               # a blob filling less of the ellipse a sphere would project to is flat (paper, tape) or partial, fraction
  bulge_max_range_m: 2.5      # within this range depth resolves a sphere's bulge: a blob must show it ..., m
  bulge_at: 0.65              # ... read this far from the blob's centre (4 sides), fraction of its radius
  bulge_min: 0.4              # ... at least this share of a sphere's (a flat thing shows about 0), fraction
  floor:                      # the floor plane fitted in depth: the camera's real pitch, roll and height
    enabled: true             # false: balls are placed through the configured mounting alone, bool
    grid_cols: 16             # depth pixels sampled per row of the grid, count
    grid_rows: 10             # rows of the grid, count
    top_row: 0.5              # the grid spans the image from this fraction of its height down, fraction
    min_range_m: 0.3          # grid points nearer than this are not used, m
    max_range_m: 3.5          # ... nor farther than this (depth noise grows with range²), m
    inlier_m: 0.015           # a point this near a candidate plane supports it, m
    iterations: 24            # RANSAC candidate planes per fit (the floor is most of the grid), count
    min_inliers: 40           # fewer floor points than this: the last estimate holds, count
    max_tilt_deg: 8.0         # a plane tilted more than this from the configured floor is not the floor, deg
    max_height_error_m: 0.08  # ... nor one this much nearer or farther than the configured height, m
    smoothing: 0.5            # share of each fit applied to the estimate, fraction
    every_frames: 2           # the floor is fitted on every this many frames (the estimate holds between), count

survey:                       # the multi-frame look before planning
  frames: 5                   # consistent frames averaged into the survey, count
  max_frames: 60              # frames looked at before planning with what was seen, count
  match_radius_m: 0.15        # a ball moving more than this between frames is not the same, m

confirm:                      # ConfirmBalls: what the decisions see (one-frame blobs are not balls)
  frames: 2                   # a ball is reported once matched in this many frames (not necessarily running: see keep_missed), count
  keep_missed: 1              # a track (confirmed or not) survives this many missed frames in a row, count
  match_m: 0.12               # a ball seen this near where the motion puts a known one is that ball, m
  match_per_m: 0.06           # ... plus this per metre of range, m/m

planner:                      # the route cost model (this robot as the behaviours drive it) and the plan rules
  mode: optimal               # optimal: exact best order; greedy: nearest ball first (baseline)
  expected_blue: 3            # blue balls in the arena, count
  straight_speed_mps: 0.44    # mean speed of a leg as the behaviours drive it (measured: path length ÷ seconds driving, arenas 0-39), m/s
  turn_rate_deg_s: 80.0       # rough-turn rate (90 deg/s at full command, less the slow-down at the end), deg/s
  dodge_speed_mps: 0.25       # speed on a dodge's diagonals (the far profile), m/s
  dodge_half_length_m: 0.35   # along-path length of each of a dodge's two diagonals, m
  dodge_switches: 2           # motion switches per dodge, count
  dodge_switch_s: 0.3         # time lost per motion switch (the wheels' response and latency), s
  dodge_overhead_s: 1.0       # fixed overhead per dodge (the turn back), s
  red_safe_range_m: 0.30      # a red ball nearer than this to a leg forces a dodge, m
  route_speed_mps: 0.42       # mean speed on a leg driven as a route round the red balls (behaviours.route: its wheel command at the calibrated speeds), m/s
  pickup_halfwidth_m: 0.10    # a blue ball this near a leg is collected on the way, m
  small_angle_deg: 5.0        # rough turns smaller than this become 0, deg
  first_nudge_deg: 5.0        # first turn is nudged this far away from the neighbouring ball, deg
  hidden_gap_m: 0.50          # assumed distance of a hidden blue ball behind its front ball, m
  brute_force_max: 7          # up to this many balls, try every order; beyond, the DP, count

behaviours:                   # the mission behaviours; speeds are fractions of full scale
  drive:                      # calibration of the real drive, for open-loop moves
    forward_full_mps: 0.5     # forward speed at command 1.0, m/s
    lateral_full_mps: 0.5     # sideways speed at command 1.0, m/s
    turn_full_deg_s: 90.0     # turn rate at command 1.0, deg/s
    response_time_s: 0.15     # the wheels reach a new command's speed with this first-order time constant, s (0: at once)
    latency_s: 0.03           # a command reaches the wheels this long after it is sent (calibrate-drive's dead time), s
    dead_band: 0.0            # commands smaller than this do not move the wheels (calibrate-drive measures it), fraction
    gain_sigma: 0.12          # how well the speeds above are known: each axis's gain is 1 give or take this (the pose filter's prior; calibrate-drive writes its fit's own), fraction
    response_sigma_s: 0.08    # ... and the response time, give or take this (the filter learns the error), s
    loop_delay_s: 0.07        # the controller's own delay from a frame to its command on the wire (a tick, the camera's latency): the run-on adds it to the latency and the response, s
  arena:                      # known before the start; KeepOffWalls uses the dead-reckoned pose
    length_m: 5.0             # arena length along x (world frame), m
    width_m: 3.0              # arena width along y, m
    start_x_m: 0.45           # the robot starts here, just in front of the basket, m
    start_y_m: 0.0            # ... and here, m
    start_yaw_deg: 0.0        # ... facing into the arena, deg
    body_length_m: 0.40       # the robot body along x, m
    body_width_m: 0.30        # the robot body along y, m
    mouth_half_width_m: 0.10  # the roller takes in a ball whose centre is this near the body's centreline (measure: half the opening's width), m
    mouth_depth_m: 0.08       # ... between the body's front and this far behind it (less a radius); the mouth's middle, where a push aims, is half this behind the front (measure: front face to the back of the opening), m
    sweep_clear_m: 0.32       # a turn on the spot sweeps a ball this near the centre (the corners reach 0.25, a ball's radius 0.036, a margin): rough turns step away from it, the turn back after a dodge and FixPose's look do not begin, m
    wall_margin_m: 0.08       # the body keeps this far from the walls, m
    push_off: 0.2             # sideways command that eases a body inside the margin away, fraction
    seen_beyond_m: 0.15       # a ball seen this far beyond a believed wall: the pose is wrong, keep off it no more, m
    green_x_m: 0.05           # the basket's green balls stand this far from its wall (world x), m
    green_half_spacing_m: 0.30  # ... and this far either side of its middle (world y), m
  localise:                   # Localise: the pose corrected by landmarks (green balls, the survey's balls)
    gate_m: 0.30              # a ball seen this near a landmark of its colour is that landmark, m
    gate_per_m: 0.15          # ... plus this per metre of range (heading drift), m/m
    max_range_m: 4.0          # balls seen farther than this are not used, m
    min_spread_m: 0.4         # landmarks this far apart also fix the heading, m
    sigma_m: 0.02             # position noise of a seen ball at the camera, m
    sigma_per_m2: 0.01        # ... growing with the square of its range, m/m²
    fix_inflation: 2.0        # the pose filter takes a sighting as this many times noisier (frames in a row err alike: the mount, the floor), factor
    noise_adapt: 0.02         # ... and scales that noise toward what the fixes' innovations show (an honest filter's average 2): each fix moves its square this share of the way (0: fixed), fraction
    noise_scale_limits: [0.55, 3.0]  # ... the scale stays within these (below, σ falls under the errors where frames err alike: a harsh camera), factor
    agree_m: 0.12             # matches whose pose shifts agree this well are kept together, m
    min_matches: 2            # fewer agreeing matches than this: no correction, count
    search_deg: 45.0          # none agreeing: the heading is searched this far either way ..., deg
    search_step_deg: 2.5      # ... in these steps, deg
    search_min_matches: 2     # ... for a turn under which this many spread matches agree, count
    refine_pose_sigma_m: 0.05 # a red landmark that agreed with a fix moves toward where the pose puts it, as if seen this much less exactly, m
    pair_spacing_tolerance_m: 0.15  # two green balls this near their known spacing are the basket's, m
    doubt_gate: 4.0           # landmarks that agree on a pose farther than this from the filter's (in its σ) widen its covariance until it is this far: the pose was surely wrong, σ
    pair_gate: 6.0            # two green balls at the basket's spacing fix the pose alone only if each is within this many σ of where the filter expects it (else a false green blob beside a true one throws a sure pose far off), σ
    start_sigma_m: 0.02       # the pose filter: the start's position is known this well, m
    start_sigma_deg: 1.0      # ... and its heading, deg
    drift_sigma_deg_s: 1.5    # ... the yaw drift while moving is 0 give or take this, deg/s
    walk_m2_per_m: 0.0004     # ... the position's variance grows this much per metre travelled (slip), m²/m
    walk_rad2_per_rad: 0.0005 # ... the heading's variance this much per radian turned, rad²/rad
    walk_rad2_per_s: 0.00005  # ... and this much per second moving, rad²/s
    gain_walk_per_s: 0.00005  # ... each gain's variance this much per second (the battery, the floor), 1/s
    drift_limit_deg_s: 5.0    # the learned yaw drift stays within this either way, deg/s
    gain_limits: [0.6, 1.5]   # learned drive gains stay within these, factor
    response_error_limits_s: [-0.12, 0.5]  # the response error the filter learns stays within these of the calibrated response (its prior: drive.response_sigma_s), s
    drift_walk_deg_s: 0.1     # the yaw drift's σ grows as this times the square root of the seconds moving (so it is never frozen by an early fix), deg/s per √s
    response_walk_s: 0.005    # ... and the response error's as this times the square root of the seconds, s per √s
  margins:                    # the gaps kept off the walls (KeepOffWalls, routes) and off red balls on a route grow with the pose's uncertainty
    sigmas: 2.0               # each gap is its base plus this many σ of the pose toward the thing kept off, count
    cap_m: 0.10               # ... σ counted up to this (beyond it the pose is lost, and wider gaps would shut every way), m
  fix_pose:                   # FixPose: a leg whose pose is too unsure looks for landmarks first
    lost_m: 0.20              # the pose's largest σ past this (twice margins.cap_m: the gaps cover half of it), m
    found_m: 0.08             # ... it turns toward the basket until σ is under this, m
    look_deg: 180.0           # ... or it has turned this far (then the leg goes on), deg
    turn_speed: 0.35          # ... at this turn command, fraction
    again_factor: 1.5         # after a look that found nothing, it looks again only once σ has grown this many times, factor
    near_m: 0.5               # it looks only with a red ball or a wall (by the pose) this near the body's front; in the open the leg drives on, m
    busy_m: 1.0               # ... and never with a blue ball in view this near, nor a green one: the approach steers by what it sees (a look turned it off its ball, which a 400° search then missed), and the green balls fix the pose themselves, m
  memory:                     # the ball model (ModelBalls): where the camera surely sees, how long red balls are kept
    visible_from_m: 0.75      # the camera surely sees a ball whole from this far ahead, m
    half_fov_deg: 25.0        # ... and within this bearing (the image edge is at 34), deg
    visible_to_m: 4.0         # ... and up to this far, m
    forget_m: 2.0             # remembered balls farther than this are forgotten, m
    landmark_match_m: 0.30    # a surveyed red ball, placed by the pose, is added unless one seen or remembered is this near, m
    trust_frames: 5           # a red ball seen in fewer frames than this ..., count
    doubt_s: 1.0              # ... is forgotten this long after it was last seen (a false blob that reached the blind zone), s
  balls:                      # the ball model: every ball seen, where it is, how it rolls, how sure, what the body does to it
    rest_walk_m2_s: 0.00001   # a resting ball's place grows this unsure per second (a bump unseen), m²/s
    roll_accel_m2_s3: 0.5     # a rolling ball's speed wanders by this (the floor, a spin), m²/s³
    rest_speed_sigma_mps: 0.05  # a resting ball's speed is 0 give or take this (sightings that show it faster set it rolling), m/s
    rest_mps: 0.03            # a ball slower than this has stopped, m/s
    roll_time_s: 0.5          # a rolling ball's speed falls by e in this long: the friction's prior, the realistic floor's (measure: roll a ball across the floor in view and fit its slowing, as the model does; sightings of rolls teach it), s
    roll_prior_weight: 1.0    # ... the prior counts as this many rolls seen (one: a floor not yet measured, σ 0.3 in log τ), count
    roll_fit_sigma: 0.3       # one roll's fitted τ is off by this in log τ (so the learned τ's σ is this / √(rolls, the prior's weight in)), log s
    push_roll: 2.0            # a ball the body brushes rolls on at this times the push's speed (the realistic floor's; measure: brush a ball with the body's side at a known speed and watch its roll), factor
    push_roll_sigma: 1.5      # ... give or take this, factor
    roll_max_mps: 0.6         # ... at most this fast (the realistic floor's, give or take 0.2; measured as push_roll), m/s
    contact_sigma_m: 0.02     # a push moves a ball this unsurely each tick it lasts, m
    frames_floor_m: 0.015     # a ball's own σ never falls below this however often seen (frames in a row err alike), m
    gate: 3.0                 # a ball seen within this many σ of a track of its colour is that ball ..., σ
    match_m: 0.15             # ... or within this distance, m
    miss_frames: 8            # a blue ball the camera should see and does not for this many frames is not there, count
    red_miss_frames: 1        # ... a red ball (what Remember red balls did: kept only where the camera cannot see), count
    in_sigmas: 2.0            # a ball taken in counts as seen in when this many σ of its place across the mouth stay inside it, σ
    carry_s: 1.0              # a landmark fix moves the balls seen this recently with the pose it corrects (they were placed by the pose that erred; what the camera saw was where they lay from the body), s
  intake:                     # the roller's reliability: how often it takes in a ball it meets, by the speed it meets it (learned from sightings and Check pick-up's looks)
    bands_mps: [0.15, 0.25, 0.35, 0.45, 0.55]  # the speed bands, each by its fastest meeting speed, m/s
    prior_taken: [0.98, 0.96, 0.93, 0.86, 0.76]  # ... the chance a ball met in each goes in, before any push: a roller not yet measured, the mean of 60 varied-world robots (seeds 10000-10059, 15 pushes a band each; docs/evaluation.md). Measure yours: push a few balls at each speed and count them in, fraction
    prior_weight: [10.0, 9.0, 5.5, 4.3, 2.3]  # ... that prior counts as this many pushes seen: the same robots' spread (its σ: a prior of p and weight n has σ √(p(1-p)/(n+1))); a roller measured with k balls a band: k, count
    spread_mps: 0.1           # a refusal at one speed counts at a slower band by e^(-Δv / this) (a roller that refuses fast refuses a little slower too), m/s
    want: 0.95                # the push meets its ball at the fastest band whose learned chance is at least this, fraction
    believe: 0.97             # a take-in nothing refuted counts as seen in when P(in | no refused ball seen) is at least this; else Check pick-up looks, fraction
    unseen_refused: 0.95      # a refused ball stays where the camera cannot see it (just ahead of the mouth, inside the 0.53 m the image starts at; the next turn swings the view away) this often, unless Check pick-up looks (followed on realistic arenas 10000-10003: every refused ball unseen), fraction
    refute_m: 0.9             # a blue ball seen where the model keeps none, this near where the mouth took one in, is that ball refused, m
    settle_s: 1.0             # a take-in not refuted this long after it counts as not seen refused (the soft count), s
    lift_travel_s: 0.3        # the lift takes this long to come down: the model's mouth takes balls in only after (measure: film the lift coming down), s
    lift_travel_sigma_s: 0.15  # ... give or take this (the model waits the travel plus 2 σ), s
  safety:
    max_observation_age_s: 0.1  # no frame arrived for this long: stop everything (3 frames at 30 fps), s
    max_latency_s: 0.3        # a frame that arrived this long after its capture is too old to steer by: stop, s
  rotate:
    speed: 1.0                # turn command of the rough turns (full: the camera's survey is done), fraction
    tolerance_deg: 2.0        # a rough turn ends this near its end heading, deg
    patience: 2.0             # ... or after this many times the time it should take (+1 s), factor
    translate: home           # which rough turns also move the body straight toward their aim: none, or home (the turn to the basket; the turns toward balls translating was measured less sure, docs/evaluation.md), choice
    translate_speed: 1.0      # ... at this command on the larger axis, fraction
    translate_within_deg: 90.0  # ... once the aim is this near the heading (the body never backs toward what the camera has not faced), deg
    translate_standoff_m: 1.0 # ... until this far from the aim (home: the basket's approach point, align.handoff_m from the green balls), m
    translate_clear_m: 0.33   # ... only while the line to the aim passes red balls and other planned blue balls this far off (else the approach needs room to dodge), m
    sweep_speed: 0.4          # a turn on the spot steps away from a ball within arena.sweep_clear_m at this command, fraction
  track:                      # TrackBlue
    far_m: 1.0                # beyond this the wide band applies, m
    near_m: 0.6               # nearer than this: the forced push, m (2019: 0.5; a ball leaves the image at ~0.53)
    band_far_m: 0.15          # lateral band left alone beyond far_m, m
    band_near_m: 0.07         # lateral band left alone within far_m, m
    far_speed: 1.0            # forward command beyond far_m, fraction
    medium_speed: 1.0         # forward command within far_m (the sideways correction's own cap slows it where the ball must be centred before it leaves the view), fraction
    turn_gain: 1.5            # turn command per radian of the ball's bearing while approaching (the curve that ends lined up; 0: sideways only), 1/rad
    max_turn: 0.4             # ... at most, fraction
    lateral_gain_per_m: 2.5   # sideways command per metre of offset, 1/m
    max_lateral: 0.5          # largest sideways command, fraction
    push_speed: 1.0           # forward command of the forced push: the ground speed at which the roller must take a ball in (lower it for a roller that bounces balls off), fraction
    push_past_m: 0.05         # the push ends when the ball, dead-reckoned from the commands sent, is this far past taking it in, m
    push_patience: 2.0        # ... or after this many times the time it should take at push_speed (+ the wheels' response), factor
    lock_m: 0.25              # the tracked ball is the one within this of last tick's target, m
    corridor_m: 0.25          # the nearest blue ball this near the centreline is tracked first, m
    line_up_s: 1.0            # lining up for longer than this near the ball ..., s
    line_up_band_m: 0.085     # ... pushes with the ball this near the centreline (the mouth takes 0.10), m
    taken_m: 0.40             # a surveyed ball this near the mouth when a push ends is the one taken in, m
    sure_within_m: 0.75       # a pick-up is seen when the pushed ball was last seen this near (it left the view ahead of the roller) ..., m
    sure_band_m: 0.07         # ... and this near the mouth's middle (the mouth takes 0.10), m (without the ball model)
    repushes: 2               # a push that ends with the model's ball not in the mouth (beside it, pushed aside) is not counted: the ball is pushed again this many times, then counted unsure (Check pick-up looks), count
    repush_speed: 0.3         # ... pushing again, or whenever the model's ball is off the mouth's middle (band_near_m), the push creeps at this forward command while it strafes onto it, fraction
  avoid:                      # AvoidRed
    band_m: 0.25              # a red ball within this lateral band ...
    trigger_m: 0.85           # ... and nearer than this triggers a dodge, m
    near_m: 0.5               # nearer than this: the more sideways profile, m
    near_forward: 0.15        # forward command of the near profile (1.4× faster, it touched red balls 3× as often in the harsh world), fraction
    near_lateral: 0.6         # sideways command of the near profile, fraction
    far_forward: 0.35         # forward command of the far profile, fraction
    far_lateral: 0.4          # sideways command of the far profile, fraction
    clear_m: 0.30             # the dodge ends when the red ball is this far aside, m
    behind_m: 0.30            # ... or this far behind the centre (the body is past it), m
    cross_cost_m: 0.5         # a dodge that sweeps across a near red ball's front counts this much longer, m
    past_target_m: 0.20       # a red ball farther than this beyond the tracked blue ball is not in the path (the push stops 0.1 past it), m
    alongside_m: 0.30         # a red ball less far ahead of the centre than this is beside the body: no sideways move into it, m
    flank_m: 0.25             # ... and leaves the lane free this far aside (half the body, a ball's radius, a margin for the memory), m
    reverse: 0.3              # with both sides shut the dodge backs straight out at this command, fraction
    max_reverse_s: 1.0        # ... for this long, s
    max_dodge_s: 3.0          # longest dodge, s
    keep_side_s: 6.0          # a dodge begun this soon after one that cleared goes the same way while it can, s
    turn_back_deg: 2.0        # turning back ends when the target is this near the centre, deg
    turn_speed: 0.3           # turn command while turning back, fraction
    max_turn_back_s: 3.0      # longest turn back, s
    slow_lead_m: 0.15         # a red ball ahead nearer than trigger_m, plus this, plus the way the body needs to come down from the speed sent to slow_forward (the drive's delays and response, DriveCalibration.brake_m) ... (filter "Slow near red balls"), m
    slow_band_m: 0.35         # ... and this near the path caps the forward command, m
    slow_forward: 0.5         # ... at this, fraction
    keep_off_m: 0.10          # a red ball's centre this near the body's outline: no motion toward it (filter "Keep off red balls"; a ball's radius, the wheels' run-down and a margin), m
    detour_grid_m: 0.05       # boxed in, a dodge plans its detour on a grid of this cell, m
    detour_reach_m: 0.45      # ... to this near the blue ball (home: align.handoff_m from the green balls' middle), m
    detour_extent_m: 1.2      # ... which reaches this far behind, beside and past the target, m
    detour_ahead_m: 0.32      # the detour keeps a red ball's centre this far ahead or behind the body's centre (half the body, a ball's radius, a margin) ..., m
    detour_lateral_m: 0.28    # ... or this far aside (more than band_m: passing it starts no dodge), m
    detour_speed: 0.5         # largest wheel command on the detour, fraction
    detour_corners: 3         # a detour goes on, planned again from each corner, through at most this many, count
  search:                     # SearchBlue and SearchGoal
    turn_speed: 0.35          # turn command while searching, fraction
    slow_speed: 0.15          # SearchGoal's turn command after slow_after_deg, fraction
    slow_after_deg: 270.0     # SearchGoal slows down after turning this far, deg
    give_up_deg: 400.0        # a search turning this far without a find ends (SearchBlue gives its ball up; SearchGoal moves to a vantage point), deg
    back_within_m: 0.75       # a ball believed nearer than this is under the camera's view: back away first, m
    back_speed: 0.4           # ... at this command, fraction
    back_max_s: 2.0           # ... for at most this long per ball, s
    vantage_m: [1.5, 2.5]     # SearchGoal, after a full turn with no green ball: it moves to this far in front of the basket (the next one each time), facing it, and searches again, m
    vantage_speed: 0.3        # ... at this command, fraction
    vantage_reach_m: 0.10     # ... until its pose is this near the point, m
  progress:                   # Unstick: wanted motion that moves the body nowhere ends in a recovery
    window_s: 3.0             # stuck after this long of wanted motion ..., s
    progress_m: 0.15          # ... in which the pose moved less than this (a back-and-forth too), m
    progress_deg: 5.0         # ... and turned less than this, deg
    min_command: 0.05         # commands smaller than this are not wanted motion, fraction
    reverse: 0.3              # the recovery steps out (back, else back and aside, else aside) at this command, fraction
    recover_s: 1.0            # ... for this long, s
    max_recoveries: 2         # after this many for one ball, it is given up, count
  route:                      # FollowRoute and the progress guard: legs planned around the red balls remembered
    grid_m: 0.05              # the route's grid of the arena has cells this big, m
    red_clear_m: 0.37         # a route keeps the robot's centre this far from a red ball's centre (half the body's diagonal, a ball's radius, a margin), m
    wall_clear_m: 0.40        # ... and this far from the walls (half the diagonal, the wall margin, room for the pose's error), m
    pass_m: 0.30              # a leg whose straight line passes every red ball this far needs no route: the reflexes drive it, m
    hysteresis_m: 0.08        # ... and a route being followed is left only when it passes them this much farther, m
    blocked_m: 0.33           # a red ball this near a leg of the route being followed blocks it (the body's half diagonal and a ball's radius are 0.29): plan again, m
    approach_m: 0.55          # a route ends this near its ball (TrackBlue takes over); home, align.handoff_m from the green balls, m
    fetch_approach_m: 1.1     # fetching a ball not held, the route ends this near where it was seen (the camera sees from 0.55 m), m
    waypoint_m: 0.08          # a waypoint this near is reached, m
    jump_m: 0.20              # the pose jumping this far in one tick (a landmark fix): plan again, m
    target_moved_m: 0.25      # the target moving this far since the route was planned (a ball that rolled): plan again, m
    speed: 0.9                # largest wheel command on a route, fraction
    turn_gain: 1.2            # turn command per rad of the target's bearing, so the camera keeps it in view, 1/rad
    max_turn: 0.4             # ... at most, fraction
    face_deg: 15.0            # at a route's end a target this far off the heading is turned to first (well inside memory.half_fov_deg, where a ball not seen counts as not there) ..., deg
    face_from_m: 0.5          # ... when it is this far or farther (nearer, the camera cannot see it anyway), m
    guard_window_s: 4.0       # progress guard: a leg that gets no nearer its goal in this long ..., s
    guard_progress_m: 0.25    # ... by this much ..., m
    guard_far_m: 0.9          # ... while the goal is farther than this (near it, lining up and squaring up take time), m
    guard_keep_out_m: 0.30    # ... is routed anew, keeping this far from where it stalled, m
    blue_clear_m: 0.30        # a route keeps the robot's centre this far from a blue ball's centre it is not going for, plus margins.sigmas σ of the ball model's place (brushed, a ball rolls off), m
    guard_ahead_m: 0.45       # ... that place being this far toward the goal from where the leg stood, m
  fetch:                      # Every ball held: balls not held when the plan is done are fetched before going home
    vantage: [[1.6, 0.0], [3.0, 0.8], [3.0, -0.8], [4.2, 0.0]]  # places a lost ball is looked for from, nearest first (world x, y), m
    look_deg: 360.0           # at each, the robot turns this far ..., deg
    turn_speed: 0.6           # ... at this command, fraction
    give_up_s: 25.0           # fetching gives up and goes home after this long (a ball the roller took in unseen may not exist on the floor), s
    lost_m: 0.70              # a blue ball seen this near where a ball was taken in (the camera sees from 0.55 m ahead of the centre) ..., m
    recheck_s: 6.0            # ... within this long after a pick-up the camera did not see go in: it was missed (the ball is on the floor), s
    plan_match_m: 0.30        # ... unless it is this near another planned ball not yet taken in, m
    match_m: 0.40             # a ball on the floor seen again this near where it was known has moved there, m
    unseen_frames: 8          # a ball on the floor where the camera looks and does not see it for this many frames is not there, count
    look_from_m: 0.48         # a pick-up the camera did not see go in is looked at: back off until its place is this far ahead (a ball refused there lies a ball's radius or more past it, so from 0.53 m on: in the image) ..., m
    look_frames: 4            # ... and watch this many frames (a ball there is confirmed in two), count
    check_s: 2.5              # ... for at most this long, s
    check_speed: 1.0          # ... backing off at this command (the place is straight ahead: the body backs away from it), fraction
  align:                      # AlignToGoal
    far_m: 1.2                # beyond this, move straight toward the square hand-off point, handoff_m out from the green balls' middle along its normal, facing the middle (it arrives square), m
    far_within_deg: 30.0      # ... its way kept this near the heading (the camera sees what is in it; off the heading the drive is faster), deg
    handoff_m: 0.75           # squared and centred this near: the final open-loop approach, m
    back_band_m: 0.15         # one green ball seen between handoff_m less this and handoff_m: turn only (nearer: back up), m
    final_range_m: 0.30       # the final approach stops with the green balls this far ahead, m
    square_tolerance_deg: 3.0 # squared when the green balls' line is this near square, deg
    centre_tolerance_m: 0.03  # centred when their midpoint is this near the centreline, m
    far_speed: 1.0            # forward command in the far phase, fraction
    approach_speed: 1.0       # forward command while squaring and in the final approach (timed on the green balls, the wheels' response allowed for), fraction
    turn_gain: 1.5            # turn command per radian of error
    lateral_gain_per_m: 3.0   # sideways command per metre off centre, 1/m
    max_turn: 0.4             # largest turn command, fraction
    max_lateral: 0.4          # largest sideways command, fraction
    lift_before_s: 0.8        # the final approach lifts the module this long before it ends, so the release finds it up (release.lift_s: the lift's own time), s
    square_on_way: 0.5        # nearer than handoff_m it squares up and centres while it closes in, as long as this share of the time left before the green balls leave the view (seen_to_m, the run-on allowed for) would do it at max_turn and max_lateral (else it stops to; 0: always stops), fraction
    seen_to_m: 0.55           # the green balls stay in the image until their middle is this near (at ±0.30 m aside they leave the ±34° view at 0.45 m), m
  release:                    # Release
    lift_s: 0.8               # the lift's own time to raise the module: the release waits until it has been up this long, s
    push_s: 0.4               # pushing in with the module up, the roller already reversing, s
    push_speed: 0.15          # forward command of the push-in, fraction
    reverse_s: 1.5            # roller reversed, from the moment the module is up, s
    front_within_m: 0.22      # the roller reverses once the body's front is this near the basket wall by the pose (the mouth, 0.04 behind it, then inside the 0.30 the basket takes); until then it pushes in, m
    reach_max_s: 1.5          # ... for at most this long, s
    spill_m: 0.45             # after the release the robot backs off to look: a blue ball seen this near where the mouth let go bounced back out, m
    look_from_m: 1.0          # ... backing off until that place is this far ahead (a ball bounced out beside the body is then in view), watching fetch.look_frames frames, m
    look_s: 4.0               # ... for at most this long (backing off at fetch.check_speed), s
    retries: 2                # ... and is fetched and released again, at most this many times, count

myrio:                        # TCP link to the NI myRIO
  host: 172.16.0.1            # myRIO address (the PC is the TCP client)
  port: 4000                  # myRIO TCP port
  connect_timeout_s: 0.5      # give up one connection attempt after, s
  send_timeout_s: 0.2         # a send blocked this long drops the link, s
  backoff_initial_s: 0.05     # first wait before reconnecting, s
  backoff_max_s: 0.5          # longest wait between reconnection attempts (a returning peer is driven again within it), s
  frame:                      # where each command goes in the 24 float32 frame (2019 map)
    forward_index: 1          # forward velocity, index
    left_index: 0             # lateral velocity, index
    turn_index: 4             # rotation rate, index
    roller_index: 14          # roller reverse (1 while releasing), index
    lift_index: 17            # lift the pick-up module (1 = up), index
    forward_sign: 1           # +1: frame + is forward
    left_sign: -1             # -1: frame + is right, ours is left
    turn_sign: -1             # -1: frame + is clockwise, ours is counter-clockwise
    roller_sign: 1            # +1: frame 1 reverses the roller
    lift_sign: 1              # +1: frame 1 lifts the module

run:                          # the robot's tick loop (corral run)
  tick_hz: 40.0               # ticks per second, whether or not a frame came (myRIO takes 20-40), 1/s
  camera_wait_s: 0.2          # longest single wait for a camera frame on its thread, s
  camera_lost_s: 1.0          # silent this long: ask whether the camera is still connected, s

teleop:                       # corral teleop: the dead man's switch
  repeat_delay_s: 0.72        # a key's first press holds its command this long: past the terminal's autorepeat delay (X11 660 ms, GNOME and macOS about 500 ms), s
  repeat_timeout_s: 0.15      # once the key repeats (every 30-40 ms), STOP this long after the last repeat, s
  panel_timeout_s: 0.3        # Foxglove's Teleop panel (publishing at 5 Hz or more): STOP this long after its last message, s

calibrate_drive:                   # corral calibrate-drive: scripted moves watched by the camera, from in front of the basket
  speeds: [0.3, 0.6]          # each move is made at each of these commands, each way, fraction of full scale
  travel_m: 0.30              # a move forward, back, left or right is timed for this travel at the configured speed, m
  turn_deg: 10.0              # a turn each way is timed for this angle at the configured rate (both green balls stay in view), deg
  probe_m: 0.08               # the first, short moves that check each axis's wiring: this far forward, back, left, right (a miswired one still keeps both green balls in view), m
  probe_deg: 8.0              # ... and a turn each way this far, deg
  ramp_command: 0.2           # the last move: the forward command rises from 0 to this, slowly, to find the dead band, fraction
  ramp_s: 4.0                 # ... over this long, s
  settle_s: 1.6               # STOP held after each move, so the wheels are still before the next, s
  rest_s: 0.8                 # the last this long of each wait is the pose at rest (medianed), s
  sim_start_x_m: 1.6          # --sim places the robot this far in front of the basket, facing it (on the robot: about as far), m
  sim_limit_s: 600.0          # --sim: moves not done by then are refused, as on the robot (they take about 150), simulated s
  min_r2: 0.85                # a fit whose first-order model explains less of an axis's poses during the moves is refused (harsh world: 0.93-1.00), R² (fraction)
  max_rmse_m: 0.08            # ... or misses the poses of forward or sideways moves by more than this (RMS; harsh world: up to 0.05), m
  max_rmse_deg: 4.0           # ... or the headings of the turns by more than this (RMS; harsh world: up to 1.9), deg
  max_noise_ratio: 4.0        # ... or by more than this many times the poses' own jitter at rest (simulated worlds: 0.9-1.6; a stall mid-move: 10), ratio
  rmse_floor_m: 0.01          # ... though a miss this small is always accepted (a camera with next to no jitter), m
  rmse_floor_deg: 0.5         # ... and a turn's this small, deg

calibrate_intake:             # corral calibrate-intake: one blue ball pushed at each speed band's pace, counted in or refused by the camera (behaviours.intake's prior)
  pushes_per_band: 4          # this many pushes counted at each band of behaviours.intake.bands_mps (the robot's speed at each: the band's fastest, less a margin), count
  retries: 3                  # a push whose outcome the camera could not tell (the ball lost) is made again this many times, then left out, count
  start_m: 0.75               # each push begins with the ball this far ahead of the body's centre (the run-up: the body reaches its pace well before the mouth; the ball leaves the image at ~0.53), m
  near_m: 0.6                 # ... a ball nearer than this is backed away from first, m
  far_m: 1.1                  # ... and one farther (up to 2 m) is driven up to start_m (a long push drifts off its line), m
  centre_m: 0.012             # ... and the ball is centred on the mouth within this sideways before the push, m
  line_up_speed: 0.3          # lining up (sideways, forward or back) is at most this command, fraction
  push_past_m: 0.05           # the push ends this far past where the mouth takes the ball in (behaviours.track.push_past_m: as the mission's), m
  back_speed: 0.5             # the drives back to the push's start, and to let the ball out, at this command, fraction
  look_s: 1.0                 # after each push, from its start, the camera looks this long for the ball refused ahead or beside; after letting it out, as long for it, s
  seen_frames: 6             # ... a ball is there when seen in this many of the look's frames at one place (a false blob comes and goes: harsh world 0.8 a frame), count
  seen_within_m: 0.08         # ... within this of each other, m
  refused_wide_m: 1.0         # a blue ball seen this far either side of the centreline, ahead of the mouth, is the ball refused, m
  drop_m: 0.25                # a ball let out lands this far ahead of the body's centre: the robot lets it out this much short of where it began, so it is pushed again from there (measure: let one out, tape from the centre), m
  let_out_s: 1.5              # the lift up and the roller reversed for this long let the ball out (measure: film it; the lift's travel and the roller's turn), s
  hand_s: 2.0                 # --sim: the ball unseen this long while the robot waits for it, the simulated user puts it back ahead, s
  sim_start_x_m: 1.2          # --sim: the robot starts this far from the basket's wall, facing into the arena, m
  sim_limit_s: 900.0          # --sim: pushes not done by then are refused (5 bands of 4 take about 200), simulated s

log:                          # run.mcap (corral sim/bench --out/run) and the live view (--live), for Foxglove
  mcap: true                  # write run.mcap beside the other files of a run, bool
  image_every: 1              # colour image every this many frames into the log, count (0 = none)
  image_scale: 0.5            # the logged image is scaled by this (the detector sees full size), factor
  jpeg_quality: 70            # JPEG quality of the logged image, percent
  depth: false                # also log the depth image (16-bit, uncompressed: large), bool
  live_port: 8765             # --live serves Foxglove's WebSocket protocol on 127.0.0.1 at this port (0: any free one, printed), port

sim:                          # the embedded world: `corral sim` and every mission test
  perception: render          # render: images through the real detector; model: geometric, no images
  world: realistic            # how the robot and camera err: ideal, realistic, harsh, fitted (corral fit-world's), or varied (a new robot each run) (sim.worlds)
  time_limit_s: 120.0         # a mission not done by then fails, simulated s
  forward_full_mps: 0.5       # forward speed at command 1.0, m/s
  lateral_full_mps: 0.5       # sideways speed at command 1.0, m/s
  turn_full_deg_s: 90.0       # turn rate at command 1.0, deg/s
  response_time_s: 0.15       # first-order time constant of the wheels, s
  body_length_m: 0.40         # robot body along x, m
  body_width_m: 0.30          # robot body along y, m
  mouth_width_m: 0.20         # roller opening at the front, m
  mouth_depth_m: 0.08         # how far into the body a ball is taken in, m
  release_zone_m: 0.30        # the mouth must be this near the basket wall to deliver, m
  wall_height_m: 0.25         # arena wall height (rendered), m
  depth_noise_per_m: 0.001    # depth noise sigma = this × range², 1/m
  color_noise: 3.0            # colour noise sigma, levels of 255
  rim_cos: 0.2                # depth is invalid where the ball's surface is this oblique, cosine
  noise_bank: 4               # pre-drawn noise images the renderer picks from, count
  model_pixel_noise: 0.5      # perception model: image position noise of a ball, px
  command_timeout_s: 2.0      # each step waits this long (wall time) for the controller's frame; none: the last command holds, s
  myrio_watchdog_s: 0.25      # the myRIO's watchdog: no frame for this long (simulated time) and the wheels stop (0: none), s
  miswiring: none             # the simulated robot wired unlike myrio.frame: none, forward_sign/left_sign/turn_sign reversed, or forward_left/forward_turn/left_turn swapped (for calibrate-drive's checks)
  worlds:                     # the world profiles; each run draws its own faults from its seed
    ideal:                    # the perfect robot: it does exactly what its calibration says
      gain_bias: 1.0          # every drive gain is this times its draw (a calibration corner: 0.85, 1.15), factor
      gain_spread: 0.0        # drive gains forward/lateral/turn drawn in 1 ± this, independently per run, fraction
      slip: 0.0               # per-tick slip: each velocity scaled by 1 + N(0, this), fraction
      yaw_drift_deg_s: 0.0    # a slow yaw drift while moving, drawn in ± this per run, deg/s
      latency_max_s: 0.0      # command latency on top of the wheels' response, drawn in [0, this] per run, s
      dead_band: 0.0          # commands smaller than this do not move the wheels, fraction
      range_noise_per_m: 0.0  # extra position noise sigma = this × range, per axis, m/m
      miss: 0.0               # probability that a ball in view is not detected in a frame, fraction
      false_blobs: 0.0        # false blobs per frame on the floor (mean of a Poisson draw), count
      distractors: 0           # coloured things outside the arena, seen over the walls, count
      frame_drop: 0.0         # probability that a frame does not come, fraction
      stalls_per_min: 0.0     # camera stalls (no frame at all) per minute, 1/min
      stall_max_s: 0.0        # a stall lasts up to this, s
      roll: 0.0               # a ball the body brushes rolls on this many times the push, factor
      mount_pitch_deg: 0.0    # the camera's real pitch is off its configured one by up to this either way, drawn per run, deg
      mount_roll_deg: 0.0     # ... its roll, deg
      mount_height_m: 0.0     # ... its height, m
      chassis_pitch_deg_per_mps2: 0.0  # the chassis pitches the camera down this much per m/s² of braking (up when accelerating), deg/(m/s²)
      camera_latency_min_s: 0.0  # frames reach the controller this long after capture or more (stamped at capture), s
      camera_latency_max_s: 0.0  # ... and at most this long, drawn per run, s
      camera_latency_jitter_s: 0.0  # ... give or take this much per frame, s
      exposure_s: 0.0         # render mode: the colour image integrates the motion over this exposure (motion blur), s
      response_time_s: 0.0    # the wheels' first-order time constant in this world (0: sim.response_time_s), s
      gain_forward: 1.0       # every forward gain is also this times (a robot whose wheels differ per axis; corral fit-world fits it), factor
      gain_lateral: 1.0       # ... every sideways gain, factor
      gain_turn: 1.0          # ... every turn gain, factor
      mount_pitch_offset_deg: 0.0  # the camera's real pitch is off its configured one by this, on top of the drawn error (a bracket bent one way), deg
      mount_roll_offset_deg: 0.0  # ... its roll, deg
      mount_height_offset_m: 0.0  # ... its height, m
      refuse_slow: 0.0           # the roller refuses (knocks back out) a ball it meets slowly and centred with this probability, fraction
      refuse_above_mps: 0.0      # ... and more often when the mouth meets the ball faster than this, m/s
      refuse_per_mps: 0.0        # ... by this much probability per m/s faster (0: speed does not matter), 1/(m/s)
      refuse_edge: 0.0           # ... and by this much more at the mouth's edge (growing with the offset squared), fraction
      bounce: 0.0                # a refused ball leaves the mouth at this times the speed it was met at, ahead and toward its side, factor
      lift_travel_s: 0.0         # the lift takes this long to come down or go up (the mouth takes balls in only once it is down), s
      roller_travel_s: 0.0       # the roller takes this long to turn from taking in to letting out, s
      roll_time_s: 0.0           # on this floor a rolling ball's speed falls by e in this long (0: sim's own, 0.3 s), s
      roll_max_mps: 0.0          # ... and a push or knock sets it rolling at most this fast (0: sim's own, 0.5 m/s), m/s
      knock: 0.0                 # balls that meet knock each other apart, keeping this fraction of their closing speed (0: they pass through), factor
      release_interval_s: 0.0    # the released balls leave the mouth one every this long, the roller reversing (0: all at once), s
      release_spill: 0.0         # a ball let go at the basket bounces back onto the floor in front of it with this probability, fraction
    realistic:                # a real omni-wheel robot on a real floor (the default)
      gain_bias: 1.0          # factor
      gain_spread: 0.15       # fraction
      slip: 0.05              # fraction
      yaw_drift_deg_s: 1.5    # deg/s
      latency_max_s: 0.06     # s
      dead_band: 0.03         # fraction
      range_noise_per_m: 0.004  # m/m
      miss: 0.05              # fraction
      false_blobs: 0.3        # count
      distractors: 2          # count
      frame_drop: 0.03        # fraction
      stalls_per_min: 2.0     # 1/min
      stall_max_s: 0.5        # s
      roll: 2.0               # factor
      mount_pitch_deg: 1.5    # deg
      mount_roll_deg: 1.0     # deg
      mount_height_m: 0.01    # m
      chassis_pitch_deg_per_mps2: 0.3  # deg/(m/s²)
      camera_latency_min_s: 0.04  # s
      camera_latency_max_s: 0.08  # s
      camera_latency_jitter_s: 0.008  # s
      exposure_s: 0.010       # s
      response_time_s: 0.0    # s
      gain_forward: 1.0       # factor
      gain_lateral: 1.0       # factor
      gain_turn: 1.0          # factor
      mount_pitch_offset_deg: 0.0  # deg
      mount_roll_offset_deg: 0.0  # deg
      mount_height_offset_m: 0.0  # m
      refuse_slow: 0.02         # fraction
      refuse_above_mps: 0.25    # m/s
      refuse_per_mps: 1.6       # 1/(m/s)
      refuse_edge: 0.3          # fraction
      bounce: 0.5               # factor
      lift_travel_s: 0.3        # s
      roller_travel_s: 0.15     # s
      roll_time_s: 0.5          # s
      roll_max_mps: 0.6         # m/s
      knock: 0.7                # factor
      release_interval_s: 0.25  # s
      release_spill: 0.01       # fraction
    harsh:                    # a tired battery, a dusty floor, a busy room
      gain_bias: 1.0          # factor
      gain_spread: 0.25       # fraction
      slip: 0.10              # fraction
      yaw_drift_deg_s: 3.0    # deg/s
      latency_max_s: 0.12     # s
      dead_band: 0.05         # fraction
      range_noise_per_m: 0.008  # m/m
      miss: 0.12              # fraction
      false_blobs: 0.8        # count
      distractors: 4          # count
      frame_drop: 0.08        # fraction
      stalls_per_min: 4.0     # 1/min
      stall_max_s: 0.5        # s
      roll: 4.0               # factor
      mount_pitch_deg: 3.0    # deg
      mount_roll_deg: 2.0     # deg
      mount_height_m: 0.02    # m
      chassis_pitch_deg_per_mps2: 0.5  # deg/(m/s²)
      camera_latency_min_s: 0.04  # s
      camera_latency_max_s: 0.12  # s
      camera_latency_jitter_s: 0.015  # s
      exposure_s: 0.025       # s
      response_time_s: 0.0    # s
      gain_forward: 1.0       # factor
      gain_lateral: 1.0       # factor
      gain_turn: 1.0          # factor
      mount_pitch_offset_deg: 0.0  # deg
      mount_roll_offset_deg: 0.0  # deg
      mount_height_offset_m: 0.0  # m
      refuse_slow: 0.05         # fraction
      refuse_above_mps: 0.2     # m/s
      refuse_per_mps: 2.5       # 1/(m/s)
      refuse_edge: 0.5          # fraction
      bounce: 0.7               # factor
      lift_travel_s: 0.5        # s
      roller_travel_s: 0.25     # s
      roll_time_s: 0.8          # s
      roll_max_mps: 0.8         # m/s
      knock: 0.8                # factor
      release_interval_s: 0.35  # s
      release_spill: 0.03       # fraction
    fitted:                   # a world fitted to a real robot's logs: corral fit-world --out writes over it (until then, the realistic robot)
      gain_bias: 1.0          # factor
      gain_spread: 0.15       # fraction
      slip: 0.05              # fraction
      yaw_drift_deg_s: 1.5    # deg/s
      latency_max_s: 0.06     # s
      dead_band: 0.03         # fraction
      range_noise_per_m: 0.004  # m/m
      miss: 0.05              # fraction
      false_blobs: 0.3        # count
      distractors: 2          # count
      frame_drop: 0.03        # fraction
      stalls_per_min: 2.0     # 1/min
      stall_max_s: 0.5        # s
      roll: 2.0               # factor
      mount_pitch_deg: 1.5    # deg
      mount_roll_deg: 1.0     # deg
      mount_height_m: 0.01    # m
      chassis_pitch_deg_per_mps2: 0.3  # deg/(m/s²)
      camera_latency_min_s: 0.04  # s
      camera_latency_max_s: 0.08  # s
      camera_latency_jitter_s: 0.008  # s
      exposure_s: 0.010       # s
      response_time_s: 0.0    # s
      gain_forward: 1.0       # factor
      gain_lateral: 1.0       # factor
      gain_turn: 1.0          # factor
      mount_pitch_offset_deg: 0.0  # deg
      mount_roll_offset_deg: 0.0  # deg
      mount_height_offset_m: 0.0  # m
      refuse_slow: 0.02         # fraction
      refuse_above_mps: 0.25    # m/s
      refuse_per_mps: 1.6       # 1/(m/s)
      refuse_edge: 0.3          # fraction
      bounce: 0.5               # factor
      lift_travel_s: 0.3        # s
      roller_travel_s: 0.15     # s
      roll_time_s: 0.5          # s
      roll_max_mps: 0.6         # m/s
      knock: 0.7                # factor
      release_interval_s: 0.25  # s
      release_spill: 0.01       # fraction
    varied:                   # a family of robots, none of them tuned on: each run draws every fault between low and high, from its seed
      low:                    # the mildest of each (units as above)
        gain_bias: 0.85           # factor
        gain_spread: 0.0          # fraction
        slip: 0.0                 # fraction
        yaw_drift_deg_s: 0.0      # deg/s
        latency_max_s: 0.0        # s
        dead_band: 0.0            # fraction
        range_noise_per_m: 0.0    # m/m
        miss: 0.0                 # fraction
        false_blobs: 0.0          # count
        distractors: 0            # count
        frame_drop: 0.0           # fraction
        stalls_per_min: 0.0       # 1/min
        stall_max_s: 0.2          # s
        roll: 1.0                 # factor
        mount_pitch_deg: 0.0      # deg
        mount_roll_deg: 0.0       # deg
        mount_height_m: 0.0       # m
        chassis_pitch_deg_per_mps2: 0.0  # deg/(m/s²)
        camera_latency_min_s: 0.03  # s
        camera_latency_max_s: 0.05  # s
        camera_latency_jitter_s: 0.0  # s
        exposure_s: 0.0           # s
        response_time_s: 0.10     # s
        gain_forward: 1.0         # factor
        gain_lateral: 1.0         # factor
        gain_turn: 1.0            # factor
        mount_pitch_offset_deg: 0.0  # deg
        mount_roll_offset_deg: 0.0  # deg
        mount_height_offset_m: 0.0  # m
        refuse_slow: 0.0            # fraction
        refuse_above_mps: 0.15      # m/s
        refuse_per_mps: 0.0         # 1/(m/s)
        refuse_edge: 0.0            # fraction
        bounce: 0.1                 # factor
        lift_travel_s: 0.0          # s
        roller_travel_s: 0.0        # s
        roll_time_s: 0.2            # s
        roll_max_mps: 0.3           # m/s
        knock: 0.0                  # factor
        release_interval_s: 0.0     # s
        release_spill: 0.0          # fraction
      high:                   # the worst of each
        gain_bias: 1.15           # factor
        gain_spread: 0.15         # fraction
        slip: 0.10                # fraction
        yaw_drift_deg_s: 3.0      # deg/s
        latency_max_s: 0.12       # s
        dead_band: 0.08           # fraction
        range_noise_per_m: 0.008  # m/m
        miss: 0.12                # fraction
        false_blobs: 0.8          # count
        distractors: 4            # count
        frame_drop: 0.08          # fraction
        stalls_per_min: 4.0       # 1/min
        stall_max_s: 0.6          # s
        roll: 4.0                 # factor
        mount_pitch_deg: 3.0      # deg
        mount_roll_deg: 2.0       # deg
        mount_height_m: 0.02      # m
        chassis_pitch_deg_per_mps2: 0.6  # deg/(m/s²)
        camera_latency_min_s: 0.10  # s
        camera_latency_max_s: 0.15  # s
        camera_latency_jitter_s: 0.02  # s
        exposure_s: 0.025         # s
        response_time_s: 0.35     # s
        gain_forward: 1.0         # factor
        gain_lateral: 1.0         # factor
        gain_turn: 1.0            # factor
        mount_pitch_offset_deg: 0.0  # deg
        mount_roll_offset_deg: 0.0  # deg
        mount_height_offset_m: 0.0  # m
        refuse_slow: 0.06           # fraction
        refuse_above_mps: 0.5       # m/s
        refuse_per_mps: 3.0         # 1/(m/s)
        refuse_edge: 0.6            # fraction
        bounce: 0.8                 # factor
        lift_travel_s: 0.5          # s
        roller_travel_s: 0.3        # s
        roll_time_s: 0.9            # s
        roll_max_mps: 0.9           # m/s
        knock: 0.9                  # factor
        release_interval_s: 0.4     # s
        release_spill: 0.03         # fraction
