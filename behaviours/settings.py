"""Thresholds and speeds of the mission behaviours (config key ``behaviours``).

Defaults are the 2019 robot's values. Speeds are fractions of full scale; ``drive`` holds the
calibration that turns them into m/s and rad/s for the open-loop moves.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from corral.behaviours.algorithms.pose_filter import FilterNoise
from corral.behaviours.drive import DriveCalibration
from corral.perception.geometry import Cov, Point, Pose2, sigma_max, sigma_toward


@dataclass(frozen=True)
class LocaliseSettings:
    """Config key ``behaviours.localise``."""
    gate_m: float = field(metadata={"range": (0.01, 3.0)})
    gate_per_m: float = field(metadata={"range": (0.0, 2.0)})
    max_range_m: float = field(metadata={"range": (0.3, 10.0)})
    min_spread_m: float = field(metadata={"range": (0.0, 5.0)})
    sigma_m: float = field(metadata={"range": (0.001, 1.0)})
    sigma_per_m2: float = field(metadata={"range": (0.0, 1.0)})
    fix_inflation: float = field(metadata={"range": (1.0, 100.0)})
    noise_adapt: float = field(metadata={"range": (0.0, 1.0)})
    noise_scale_limits: tuple[float, ...] = field(metadata={"range": (0.05, 20.0)})
    agree_m: float = field(metadata={"range": (0.0, 2.0)})
    min_matches: int = field(metadata={"range": (1, 10)})
    search_deg: float = field(metadata={"range": (0.0, 180.0)})
    search_step_deg: float = field(metadata={"range": (0.1, 45.0)})
    search_min_matches: int = field(metadata={"range": (2, 20)})
    refine_pose_sigma_m: float = field(metadata={"range": (0.0, 1.0)})
    pair_spacing_tolerance_m: float = field(metadata={"range": (0.0, 1.0)})
    doubt_gate: float = field(metadata={"range": (1.0, 100.0)})
    pair_gate: float = field(metadata={"range": (1.0, 1000.0)})
    start_sigma_m: float = field(metadata={"range": (0.0, 1.0)})
    start_sigma_deg: float = field(metadata={"range": (0.0, 45.0)})
    drift_sigma_deg_s: float = field(metadata={"range": (0.0, 45.0)})
    walk_m2_per_m: float = field(metadata={"range": (0.0, 1.0)})
    walk_rad2_per_rad: float = field(metadata={"range": (0.0, 1.0)})
    walk_rad2_per_s: float = field(metadata={"range": (0.0, 1.0)})
    gain_walk_per_s: float = field(metadata={"range": (0.0, 1.0)})
    drift_limit_deg_s: float = field(metadata={"range": (0.0, 45.0)})
    gain_limits: tuple[float, ...] = field(metadata={"range": (0.2, 5.0)})
    response_error_limits_s: tuple[float, ...] = field(metadata={"range": (-1.0, 2.0)})
    drift_walk_deg_s: float = field(metadata={"range": (0.0, 10.0)})
    response_walk_s: float = field(metadata={"range": (0.0, 1.0)})

    def sigma_at(self, range_m: float) -> float:
        """The detector's position noise of a ball seen at ``range_m``, m."""
        return self.sigma_m + self.sigma_per_m2 * range_m * range_m

    def noise(self, drive: DriveCalibration) -> FilterNoise:
        """What the pose filter assumes of the drive and the start.

        The priors of the gains and of the response error are the calibration's own.
        """
        lo, hi = min(self.gain_limits), max(self.gain_limits)
        return FilterNoise(start_sigma_m=self.start_sigma_m,
                           start_sigma_deg=self.start_sigma_deg, gain_sigma=drive.gain_sigma,
                           drift_sigma_deg_s=self.drift_sigma_deg_s,
                           walk_m2_per_m=self.walk_m2_per_m,
                           walk_rad2_per_rad=self.walk_rad2_per_rad,
                           walk_rad2_per_s=self.walk_rad2_per_s,
                           gain_walk_per_s=self.gain_walk_per_s, gain_limits=(lo, hi),
                           drift_limit_deg_s=self.drift_limit_deg_s,
                           response_sigma_s=drive.response_sigma_s,
                           response_limits_s=(min(self.response_error_limits_s),
                                              max(self.response_error_limits_s)),
                           drift_walk_deg_s=self.drift_walk_deg_s,
                           response_walk_s=self.response_walk_s)


@dataclass(frozen=True)
class MarginSettings:
    """Config key ``behaviours.margins``: the gaps to walls and red balls grow with the pose's σ.

    A base gap is for a robot that is where it believes; the robot is truly within k σ of
    its pose (σ toward the thing kept off), so the gap is the base plus k σ, σ counted up to
    a cap (beyond it the pose is lost, and a wider gap would only shut every way).
    """
    sigmas: float = field(metadata={"range": (0.0, 10.0)})
    cap_m: float = field(metadata={"range": (0.0, 2.0)})

    def extra(self, cov: Cov | None, direction: Point | None = None) -> float:
        """K σ toward ``direction`` (world frame; None: the largest σ), m."""
        sigma = sigma_max(cov) if direction is None else sigma_toward(cov, direction)
        return self.sigmas * min(sigma, self.cap_m)


@dataclass(frozen=True)
class FixPoseSettings:
    """Config key ``behaviours.fix_pose``: FixPose, looking for landmarks before guessing."""
    lost_m: float = field(metadata={"range": (0.01, 5.0)})
    found_m: float = field(metadata={"range": (0.01, 5.0)})
    look_deg: float = field(metadata={"range": (10.0, 720.0)})
    turn_speed: float = field(metadata={"range": (0.05, 1.0)})
    again_factor: float = field(metadata={"range": (1.0, 10.0)})
    near_m: float = field(metadata={"range": (0.0, 5.0)})
    busy_m: float = field(metadata={"range": (0.0, 5.0)})


@dataclass(frozen=True)
class SafetySettings:
    """Config key ``behaviours.safety``."""
    max_observation_age_s: float = field(metadata={"range": (0.01, 10.0)})
    max_latency_s: float = field(metadata={"range": (0.0, 10.0)})


@dataclass(frozen=True)
class RotateSettings:
    """Config key ``behaviours.rotate``."""
    speed: float = field(metadata={"range": (0.05, 1.0)})
    tolerance_deg: float = field(metadata={"range": (0.1, 30.0)})
    patience: float = field(metadata={"range": (1.0, 10.0)})
    translate: str = field(metadata={"choices": ("none", "home")})
    translate_speed: float = field(metadata={"range": (0.0, 1.0)})
    translate_within_deg: float = field(metadata={"range": (0.0, 180.0)})
    translate_standoff_m: float = field(metadata={"range": (0.0, 5.0)})
    translate_clear_m: float = field(metadata={"range": (0.0, 2.0)})
    sweep_speed: float = field(metadata={"range": (0.0, 1.0)})


@dataclass(frozen=True)
class TrackSettings:
    """Config key ``behaviours.track``."""
    far_m: float = field(metadata={"range": (0.1, 5.0)})
    near_m: float = field(metadata={"range": (0.1, 2.0)})
    band_far_m: float = field(metadata={"range": (0.0, 1.0)})
    band_near_m: float = field(metadata={"range": (0.0, 1.0)})
    far_speed: float = field(metadata={"range": (0.0, 1.0)})
    medium_speed: float = field(metadata={"range": (0.0, 1.0)})
    turn_gain: float = field(metadata={"range": (0.0, 10.0)})
    max_turn: float = field(metadata={"range": (0.0, 1.0)})
    lateral_gain_per_m: float = field(metadata={"range": (0.0, 20.0)})
    max_lateral: float = field(metadata={"range": (0.0, 1.0)})
    push_speed: float = field(metadata={"range": (0.01, 1.0)})
    push_past_m: float = field(metadata={"range": (0.0, 1.0)})
    push_patience: float = field(metadata={"range": (1.0, 10.0)})
    lock_m: float = field(metadata={"range": (0.0, 2.0)})
    corridor_m: float = field(metadata={"range": (0.0, 2.0)})
    line_up_s: float = field(metadata={"range": (0.0, 10.0)})
    line_up_band_m: float = field(metadata={"range": (0.0, 0.5)})
    taken_m: float = field(metadata={"range": (0.0, 2.0)})
    sure_within_m: float = field(metadata={"range": (0.0, 3.0)})
    sure_band_m: float = field(metadata={"range": (0.0, 0.5)})
    repushes: int = field(metadata={"range": (0, 10)})
    repush_speed: float = field(metadata={"range": (0.0, 1.0)})


@dataclass(frozen=True)
class AvoidSettings:
    """Config key ``behaviours.avoid``: the red-ball dodge and the red-ball filters."""
    band_m: float = field(metadata={"range": (0.0, 1.0)})
    trigger_m: float = field(metadata={"range": (0.1, 3.0)})
    near_m: float = field(metadata={"range": (0.05, 2.0)})
    near_forward: float = field(metadata={"range": (-1.0, 1.0)})
    near_lateral: float = field(metadata={"range": (0.0, 1.0)})
    far_forward: float = field(metadata={"range": (-1.0, 1.0)})
    far_lateral: float = field(metadata={"range": (0.0, 1.0)})
    clear_m: float = field(metadata={"range": (0.0, 1.0)})
    behind_m: float = field(metadata={"range": (0.0, 1.0)})
    cross_cost_m: float = field(metadata={"range": (0.0, 10.0)})
    past_target_m: float = field(metadata={"range": (0.0, 2.0)})
    alongside_m: float = field(metadata={"range": (0.0, 2.0)})
    flank_m: float = field(metadata={"range": (0.0, 1.0)})
    reverse: float = field(metadata={"range": (0.0, 1.0)})
    max_reverse_s: float = field(metadata={"range": (0.0, 10.0)})
    max_dodge_s: float = field(metadata={"range": (0.1, 20.0)})
    keep_side_s: float = field(metadata={"range": (0.0, 120.0)})
    turn_back_deg: float = field(metadata={"range": (0.5, 90.0)})
    turn_speed: float = field(metadata={"range": (0.05, 1.0)})
    max_turn_back_s: float = field(metadata={"range": (0.1, 20.0)})
    slow_lead_m: float = field(metadata={"range": (0.0, 5.0)})
    slow_band_m: float = field(metadata={"range": (0.0, 2.0)})
    slow_forward: float = field(metadata={"range": (0.0, 1.0)})
    keep_off_m: float = field(metadata={"range": (0.0, 1.0)})
    detour_grid_m: float = field(metadata={"range": (0.01, 0.5)})
    detour_extent_m: float = field(metadata={"range": (0.2, 5.0)})
    detour_ahead_m: float = field(metadata={"range": (0.0, 2.0)})
    detour_lateral_m: float = field(metadata={"range": (0.0, 2.0)})
    detour_reach_m: float = field(metadata={"range": (0.0, 3.0)})
    detour_speed: float = field(metadata={"range": (0.05, 1.0)})
    detour_corners: int = field(metadata={"range": (1, 20)})


@dataclass(frozen=True)
class SearchSettings:
    """Config key ``behaviours.search``."""
    turn_speed: float = field(metadata={"range": (0.05, 1.0)})
    slow_speed: float = field(metadata={"range": (0.05, 1.0)})
    slow_after_deg: float = field(metadata={"range": (0.0, 3600.0)})
    give_up_deg: float = field(metadata={"range": (10.0, 7200.0)})
    back_within_m: float = field(metadata={"range": (0.0, 3.0)})
    back_speed: float = field(metadata={"range": (0.05, 1.0)})
    back_max_s: float = field(metadata={"range": (0.0, 30.0)})
    vantage_m: tuple[float, ...] = field(metadata={"range": (0.3, 4.5)})
    vantage_speed: float = field(metadata={"range": (0.05, 1.0)})
    vantage_reach_m: float = field(metadata={"range": (0.02, 1.0)})


@dataclass(frozen=True)
class ProgressSettings:
    """Config key ``behaviours.progress``: Unstick."""
    window_s: float = field(metadata={"range": (0.1, 60.0)})
    progress_m: float = field(metadata={"range": (0.0, 2.0)})
    progress_deg: float = field(metadata={"range": (0.0, 180.0)})
    min_command: float = field(metadata={"range": (0.0, 1.0)})
    reverse: float = field(metadata={"range": (0.0, 1.0)})
    recover_s: float = field(metadata={"range": (0.0, 10.0)})
    max_recoveries: int = field(metadata={"range": (0, 100)})


@dataclass(frozen=True)
class RouteSettings:
    """Config key ``behaviours.route``: the route planner, its follower and progress guard."""

    grid_m: float = field(metadata={"range": (0.01, 0.5)})
    red_clear_m: float = field(metadata={"range": (0.0, 2.0)})
    wall_clear_m: float = field(metadata={"range": (0.0, 1.0)})
    pass_m: float = field(metadata={"range": (0.0, 2.0)})
    hysteresis_m: float = field(metadata={"range": (0.0, 1.0)})
    blocked_m: float = field(metadata={"range": (0.0, 2.0)})
    approach_m: float = field(metadata={"range": (0.0, 3.0)})
    fetch_approach_m: float = field(metadata={"range": (0.3, 3.0)})
    waypoint_m: float = field(metadata={"range": (0.01, 1.0)})
    jump_m: float = field(metadata={"range": (0.01, 2.0)})
    target_moved_m: float = field(metadata={"range": (0.01, 2.0)})
    speed: float = field(metadata={"range": (0.05, 1.0)})
    turn_gain: float = field(metadata={"range": (0.0, 10.0)})
    max_turn: float = field(metadata={"range": (0.0, 1.0)})
    face_deg: float = field(metadata={"range": (1.0, 90.0)})
    face_from_m: float = field(metadata={"range": (0.0, 3.0)})
    guard_window_s: float = field(metadata={"range": (0.5, 60.0)})
    guard_progress_m: float = field(metadata={"range": (0.01, 2.0)})
    guard_far_m: float = field(metadata={"range": (0.0, 5.0)})
    guard_keep_out_m: float = field(metadata={"range": (0.0, 2.0)})
    blue_clear_m: float = field(metadata={"range": (0.0, 2.0)})
    guard_ahead_m: float = field(metadata={"range": (0.0, 2.0)})


@dataclass(frozen=True)
class FetchSettings:
    """Config key ``behaviours.fetch``: balls not held at the end of the plan."""
    vantage: tuple[tuple[float, float], ...] = field(metadata={"range": (-50.0, 50.0)})
    look_deg: float = field(metadata={"range": (10.0, 720.0)})
    turn_speed: float = field(metadata={"range": (0.05, 1.0)})
    give_up_s: float = field(metadata={"range": (0.0, 600.0)})
    lost_m: float = field(metadata={"range": (0.05, 2.0)})
    recheck_s: float = field(metadata={"range": (0.0, 60.0)})
    plan_match_m: float = field(metadata={"range": (0.0, 2.0)})
    match_m: float = field(metadata={"range": (0.01, 2.0)})
    unseen_frames: int = field(metadata={"range": (1, 100)})
    look_from_m: float = field(metadata={"range": (0.0, 3.0)})
    look_frames: int = field(metadata={"range": (1, 100)})
    check_s: float = field(metadata={"range": (0.0, 20.0)})
    check_speed: float = field(metadata={"range": (0.05, 1.0)})


@dataclass(frozen=True)
class AlignSettings:
    """Config key ``behaviours.align``."""
    far_m: float = field(metadata={"range": (0.2, 5.0)})
    handoff_m: float = field(metadata={"range": (0.3, 3.0)})
    back_band_m: float = field(metadata={"range": (0.0, 2.0)})
    final_range_m: float = field(metadata={"range": (0.05, 2.0)})
    square_tolerance_deg: float = field(metadata={"range": (0.1, 45.0)})
    centre_tolerance_m: float = field(metadata={"range": (0.005, 0.5)})
    far_speed: float = field(metadata={"range": (0.0, 1.0)})
    approach_speed: float = field(metadata={"range": (0.01, 1.0)})
    turn_gain: float = field(metadata={"range": (0.0, 10.0)})
    lateral_gain_per_m: float = field(metadata={"range": (0.0, 20.0)})
    max_turn: float = field(metadata={"range": (0.0, 1.0)})
    max_lateral: float = field(metadata={"range": (0.0, 1.0)})
    lift_before_s: float = field(metadata={"range": (0.0, 10.0)})
    square_on_way: float = field(metadata={"range": (0.0, 1.0)})
    seen_to_m: float = field(metadata={"range": (0.0, 3.0)})
    far_within_deg: float = field(metadata={"range": (0.0, 45.0)})


@dataclass(frozen=True)
class ReleaseSettings:
    """Config key ``behaviours.release``."""
    lift_s: float = field(metadata={"range": (0.0, 10.0)})
    push_s: float = field(metadata={"range": (0.0, 10.0)})
    push_speed: float = field(metadata={"range": (0.0, 1.0)})
    reverse_s: float = field(metadata={"range": (0.0, 20.0)})
    front_within_m: float = field(metadata={"range": (0.0, 2.0)})
    reach_max_s: float = field(metadata={"range": (0.0, 10.0)})
    spill_m: float = field(metadata={"range": (0.0, 2.0)})
    look_from_m: float = field(metadata={"range": (0.3, 3.0)})
    look_s: float = field(metadata={"range": (0.0, 20.0)})
    retries: int = field(metadata={"range": (0, 10)})


@dataclass(frozen=True)
class BallSettings:
    """Config key ``behaviours.balls``: the ball model (behaviours/algorithms/balls.py)."""
    rest_walk_m2_s: float = field(metadata={"range": (0.0, 0.1)})
    roll_accel_m2_s3: float = field(metadata={"range": (0.0, 100.0)})
    rest_speed_sigma_mps: float = field(metadata={"range": (0.0001, 1.0)})
    rest_mps: float = field(metadata={"range": (0.0, 1.0)})
    roll_time_s: float = field(metadata={"range": (0.01, 10.0)})
    roll_prior_weight: float = field(metadata={"range": (0.0, 1000.0)})
    roll_fit_sigma: float = field(metadata={"range": (0.01, 5.0)})
    push_roll: float = field(metadata={"range": (0.0, 20.0)})
    push_roll_sigma: float = field(metadata={"range": (0.0, 20.0)})
    roll_max_mps: float = field(metadata={"range": (0.0, 5.0)})
    contact_sigma_m: float = field(metadata={"range": (0.0, 0.5)})
    frames_floor_m: float = field(metadata={"range": (0.0, 0.5)})
    gate: float = field(metadata={"range": (0.5, 20.0)})
    match_m: float = field(metadata={"range": (0.01, 1.0)})
    miss_frames: int = field(metadata={"range": (1, 100)})
    red_miss_frames: int = field(metadata={"range": (1, 100)})
    in_sigmas: float = field(metadata={"range": (0.0, 10.0)})
    carry_s: float = field(metadata={"range": (0.0, 10.0)})


@dataclass(frozen=True)
class IntakeSettings:
    """Config key ``behaviours.intake``: the roller's reliability (algorithms/intake.py)."""
    bands_mps: tuple[float, ...] = field(metadata={"range": (0.01, 5.0)})
    prior_taken: tuple[float, ...] = field(metadata={"range": (0.01, 0.999)})
    prior_weight: tuple[float, ...] = field(metadata={"range": (0.1, 1000.0)})
    spread_mps: float = field(metadata={"range": (0.001, 5.0)})
    want: float = field(metadata={"range": (0.0, 1.0)})
    believe: float = field(metadata={"range": (0.0, 1.0)})
    unseen_refused: float = field(metadata={"range": (0.0, 1.0)})
    refute_m: float = field(metadata={"range": (0.05, 3.0)})
    settle_s: float = field(metadata={"range": (0.0, 10.0)})
    lift_travel_s: float = field(metadata={"range": (0.0, 5.0)})
    lift_travel_sigma_s: float = field(metadata={"range": (0.0, 5.0)})

    def __post_init__(self) -> None:
        if not (len(self.bands_mps) == len(self.prior_taken) == len(self.prior_weight)):
            raise ValueError("bands_mps, prior_taken and prior_weight must be as long")
        if list(self.bands_mps) != sorted(self.bands_mps):
            raise ValueError("bands_mps must rise")


@dataclass(frozen=True)
class MemorySettings:
    """Config key ``behaviours.memory``: where the camera sees; how red balls are kept."""
    visible_from_m: float = field(metadata={"range": (0.0, 3.0)})
    half_fov_deg: float = field(metadata={"range": (1.0, 90.0)})
    visible_to_m: float = field(metadata={"range": (0.5, 10.0)})
    forget_m: float = field(metadata={"range": (0.1, 10.0)})
    landmark_match_m: float = field(metadata={"range": (0.0, 2.0)})
    trust_frames: int = field(metadata={"range": (1, 100)})
    doubt_s: float = field(metadata={"range": (0.0, 60.0)})


@dataclass(frozen=True)
class ArenaSettings:
    """What is known of the arena before the start (docs/contracts.md's field facts)."""

    length_m: float = field(metadata={"range": (0.5, 50.0)})
    width_m: float = field(metadata={"range": (0.5, 50.0)})
    start_x_m: float = field(metadata={"range": (0.0, 50.0)})
    start_y_m: float = field(metadata={"range": (-25.0, 25.0)})
    start_yaw_deg: float = field(metadata={"range": (-360.0, 360.0)})
    body_length_m: float = field(metadata={"range": (0.05, 2.0)})
    body_width_m: float = field(metadata={"range": (0.05, 2.0)})
    wall_margin_m: float = field(metadata={"range": (0.0, 1.0)})
    push_off: float = field(metadata={"range": (0.0, 1.0)})
    seen_beyond_m: float = field(metadata={"range": (0.0, 5.0)})
    green_x_m: float = field(metadata={"range": (-1.0, 50.0)})
    green_half_spacing_m: float = field(metadata={"range": (0.01, 5.0)})
    mouth_half_width_m: float = field(metadata={"range": (0.005, 1.0)})
    mouth_depth_m: float = field(metadata={"range": (0.0, 0.5)})
    sweep_clear_m: float = field(metadata={"range": (0.0, 2.0)})

    @property
    def start(self) -> Pose2:
        """The start pose (world x, y in m, yaw in rad)."""
        return Pose2(self.start_x_m, self.start_y_m, math.radians(self.start_yaw_deg))

    @property
    def basket(self) -> Point:
        """The basket's middle, between the two green balls (world frame), m."""
        return (self.green_x_m, 0.0)

    @property
    def mouth_x_m(self) -> float:
        """The roller mouth's middle, ahead of the centre: the front less half its depth, m."""
        return self.body_length_m / 2 - self.mouth_depth_m / 2


@dataclass(frozen=True)
class BehaviourSettings:
    """Config key ``behaviours``: each behaviour's section."""
    drive: DriveCalibration
    arena: ArenaSettings
    localise: LocaliseSettings
    margins: MarginSettings
    fix_pose: FixPoseSettings
    memory: MemorySettings
    balls: BallSettings
    intake: IntakeSettings
    safety: SafetySettings
    rotate: RotateSettings
    track: TrackSettings
    avoid: AvoidSettings
    progress: ProgressSettings
    route: RouteSettings
    fetch: FetchSettings
    search: SearchSettings
    align: AlignSettings
    release: ReleaseSettings


@dataclass(frozen=True)
class CalibrateDriveSettings:
    """Config key ``calibrate_drive``: the scripted moves of ``corral calibrate-drive``."""

    speeds: tuple[float, ...] = field(metadata={"range": (0.05, 1.0)})
    travel_m: float = field(metadata={"range": (0.05, 0.5)})
    turn_deg: float = field(metadata={"range": (3.0, 45.0)})
    probe_m: float = field(metadata={"range": (0.02, 0.3)})
    probe_deg: float = field(metadata={"range": (2.0, 30.0)})
    ramp_command: float = field(metadata={"range": (0.05, 0.5)})
    ramp_s: float = field(metadata={"range": (0.5, 20.0)})
    settle_s: float = field(metadata={"range": (0.3, 5.0)})
    rest_s: float = field(metadata={"range": (0.1, 2.0)})
    sim_start_x_m: float = field(metadata={"range": (0.8, 3.0)})
    sim_limit_s: float = field(metadata={"range": (1.0, 3600.0)})
    min_r2: float = field(metadata={"range": (0.0, 1.0)})
    max_rmse_m: float = field(metadata={"range": (0.001, 1.0)})
    max_rmse_deg: float = field(metadata={"range": (0.01, 45.0)})
    max_noise_ratio: float = field(metadata={"range": (1.0, 100.0)})
    rmse_floor_m: float = field(metadata={"range": (0.0, 0.2)})
    rmse_floor_deg: float = field(metadata={"range": (0.0, 10.0)})


@dataclass(frozen=True)
class CalibrateIntakeSettings:
    """Config key ``calibrate_intake``: the pushes of ``corral calibrate-intake``."""

    pushes_per_band: int = field(metadata={"range": (1, 50)})
    retries: int = field(metadata={"range": (0, 20)})
    start_m: float = field(metadata={"range": (0.4, 2.0)})
    near_m: float = field(metadata={"range": (0.3, 2.0)})
    far_m: float = field(metadata={"range": (0.5, 2.0)})
    centre_m: float = field(metadata={"range": (0.002, 0.1)})
    line_up_speed: float = field(metadata={"range": (0.05, 1.0)})
    push_past_m: float = field(metadata={"range": (0.0, 0.3)})
    back_speed: float = field(metadata={"range": (0.05, 1.0)})
    look_s: float = field(metadata={"range": (0.1, 10.0)})
    seen_frames: int = field(metadata={"range": (1, 100)})
    seen_within_m: float = field(metadata={"range": (0.01, 0.5)})
    refused_wide_m: float = field(metadata={"range": (0.1, 3.0)})
    drop_m: float = field(metadata={"range": (0.1, 1.0)})
    let_out_s: float = field(metadata={"range": (0.1, 10.0)})
    hand_s: float = field(metadata={"range": (0.1, 60.0)})
    sim_start_x_m: float = field(metadata={"range": (0.5, 3.0)})
    sim_limit_s: float = field(metadata={"range": (1.0, 3600.0)})

    def __post_init__(self) -> None:
        if not self.near_m <= self.start_m <= self.far_m:
            raise ValueError("near_m ≤ start_m ≤ far_m expected")
