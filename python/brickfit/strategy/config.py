"""Every number the grasp strategies use, in one place (SI units)."""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np


@dataclass(frozen=True)
class StrategyConfig:
    """The strategies' settings. Distances are from the base's centre to the brick's centre
    on the ground, in metres; times in seconds of the robot's clock."""

    # Driving (thesis sec. 4, stages 1-2 and 4).
    standoff: float = 0.72            # the base stops with the brick this far ahead
    observe_margin: float = 0.5       # before the reach the base stays this much further away
    cruise_speed: float = 0.8         # m/s
    accel: float = 1.0                # m/s^2, the planned acceleration (the base's limit)
    brake_decel: float = 0.8          # m/s^2, the planned braking to the stand-off
    max_reverse: float = 0.3          # m/s, backing up to the stand-off
    turn_gain: float = 2.5            # rad/s of turn rate per rad of bearing
    # Aligned approach (stockpiles): the base comes in along the brick's length axis, so that
    # its footprint stays in the brick's own corridor between the neighbouring rows
    # (MotionController.drive_to_pose): before the reach it waits on the axis align_join behind
    # the stand-off (joining the axis align_join further back still, or steeper), until the
    # reach (nonstop: in_reach also asks for the base on the axis, facing the brick); the last
    # stretch is straight at the brick. False: straight at it all the way (the thesis's).
    align: bool = False
    align_min_angle: float = float(np.radians(20.0))  # ... when the straight line to the brick is this far off its axis
    align_lookahead: float = 0.6      # m, on the axis the base steers for a point this far ahead on it
    align_join: float = 0.2           # m: behind the stand-off the base joins the axis at least this far
    align_turn_only: float = float(np.radians(20.0))  # on the way in, a point this far aside: turn on the spot
    align_capture: float = 0.06       # m from the stand-off point: turn on the spot to face the brick there
    align_reverse: float = 0.5        # m: a join point behind the base and this near is backed up to
    align_lateral: float = 0.08       # m: the base this near the axis is on it, and may start the reach ...
    align_reach_heading: float = float(np.radians(20.0))  # ... and facing the brick within this
    # Paper strategy (Fig. 11): where the base stops to let the estimate converge.
    stop_distance: float = 1.3        # within this distance (>= standoff + observe_margin)
    settle_min: float = 0.25          # shortest stop
    # Convergence of the estimate: std of the last estimates in the world (odometry) frame.
    converged_position: float = 0.004
    converged_yaw: float = float(np.radians(1.5))
    converged_window: int = 8
    loose_factor: float = 3.0         # "in reach" accepts this many times the bounds
    in_reach_margin: float = 0.6      # nonstop: the reach starts within standoff + this
    lost_timeout: float = 1.5         # without a valid estimate: back to searching
    lost_reaching: float = 3.0        # nonstop: ... once reaching (the wrist camera is too close to see)
    fresh_estimate: float = 0.1       # the newest estimate at most this old for "found" and "converged"
    # The camera's look posture (the eye above the shoulder, looking at the target).
    shoulder: tuple[float, float, float] = (0.22, 0.0, 0.32)  # in the base frame
    eye_out: float = 0.35             # the eye this far out from the shoulder, horizontally
    eye_up: float = 0.35              # ... and this far above it
    look_ahead: float = 1.1           # paper: fixed look point ahead of the base
    look_height: float = 0.1          # height of the look point when only the ground is known
    # Reaching and gripping.
    hover: float = 0.06               # above the plate before the last approach
    press: float = 0.004              # into the plate when descending onto it
    ik_tolerance: float = 0.01        # an IK solution counts within this position error
    hover_tolerance: float = 0.05     # rad, joints near the hover pose (the base still moves in)
    grasp_tolerance: float = 0.03     # rad, joints at the grasp pose
    base_at_goal: float = 0.04        # stand-off error within which the arm descends
    grip_timeout: float = 0.6         # magnet on without contact this long: a missed grip
    # Lifting: the lift counts when the robot senses it (magnet contact kept, magnet raised).
    lift: float = 0.25                # commanded rise of the magnet
    lift_check: float = 0.10          # the magnet at least this much above where it gripped
    lift_hold: float = 1.0            # ... for this long with the contact kept
    lift_timeout: float = 4.0         # not lifted within this long: a failed lift
    # 0: the arm moves to the lift pose in one joint-space move (its magnet arcs on the way).
    # > 0 (m/s): the magnet's target rises straight up at this speed, solved each step, so a
    # brick between touching neighbours leaves without dragging them (stockpile trials).
    lift_speed: float = 0.0
    contact_debounce: float = 0.1     # contact lost this long: the grip is lost
    # Retries: a failed grip or lift releases, backs off and tries again from a new estimate.
    max_attempts: int = 3
    retreat_time: float = 0.8         # s with the arm back in the look posture before searching
    trial_timeout: float = 25.0

    def __post_init__(self) -> None:
        for f in fields(self):
            v = getattr(self, f.name)
            if f.name == "shoulder":
                if len(v) != 3 or not all(np.isfinite(v)):
                    raise ValueError(f"shoulder: expected 3 finite numbers (m), got {v!r}")
                continue
            if f.name == "align":
                if not isinstance(v, (bool, np.bool_)):
                    raise ValueError(f"align: expected True or False, got {v!r}")
                continue
            if not np.isfinite(v) or v < 0:
                raise ValueError(f"{f.name}: expected a finite value >= 0, got {v!r}")
        if not self.align_min_angle <= np.pi / 2:
            raise ValueError(f"align_min_angle: expected an angle in [0, pi/2] rad, got {self.align_min_angle!r}")
        if not 0 < self.align_turn_only < np.pi / 2:
            raise ValueError(f"align_turn_only: expected an angle in (0, pi/2) rad, got {self.align_turn_only!r}")
        if self.align_lookahead <= 0:
            raise ValueError(f"align_lookahead: expected > 0 m, got {self.align_lookahead!r}")
        if self.align and self.align_join + self.align_capture >= self.in_reach_margin:
            # the aligned base waits align_join behind the stand-off: in_reach must fire there
            raise ValueError(f"align_join + align_capture: expected < in_reach_margin ({self.in_reach_margin} m) "
                             f"with align, got {self.align_join + self.align_capture}")
        if self.converged_window < 2:
            raise ValueError(f"converged_window: expected at least 2 estimates, got {self.converged_window}")
        if self.max_attempts < 1:
            raise ValueError(f"max_attempts: expected at least 1, got {self.max_attempts}")
        if self.stop_distance < self.standoff + self.observe_margin:
            raise ValueError(f"stop_distance: expected >= standoff + observe_margin "
                             f"({self.standoff + self.observe_margin} m), got {self.stop_distance}")
