"""Motion primitives of the strategies: drive the base, aim the camera, reach, lift.

The controller only commands; it decides nothing. The policies (``grasp.py``, ``paper.py``,
``nonstop.py``) call it from the nets' actions and from the activities of the marked stage places.
"""

from __future__ import annotations

from typing import Optional

import numpy as np
import numpy.typing as npt

from brickfit.geometry import along_across, planar_yaw, wrap_angle
from brickfit.strategy.config import StrategyConfig
from brickfit.strategy.interface import RobotInterface, Sensors


def planned_speed(remaining: float, config: StrategyConfig) -> float:
    """The trapezoidal profile's speed with ``remaining`` metres to the stand-off: cruise, then
    brake at ``brake_decel`` to stop there (negative: back up)."""
    return float(np.sign(remaining) * min(config.cruise_speed, np.sqrt(2 * config.brake_decel * abs(remaining))))


def planned_distance(start: float, config: StrategyConfig, duration: float, dt: float = 1 / 30,
                     standoff: Optional[float] = None) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """The planned distance to the brick over time, from ``start`` metres: accelerate at
    ``accel``, cruise, brake to the stand-off (the thesis's expected outcome, Fig. 16)."""
    standoff = config.standoff if standoff is None else standoff
    d, v, t, ts, ds = float(start), 0.0, 0.0, [0.0], [float(start)]
    while t < duration:
        v = min(v + config.accel * dt, planned_speed(max(0.0, d - standoff), config))
        d -= v * dt
        t += dt
        ts.append(t)
        ds.append(d)
    return np.array(ts), np.array(ds)


def standoff_pose(base_xy: npt.ArrayLike, target_xy: npt.ArrayLike, axis: npt.ArrayLike,
                  standoff: float) -> tuple[npt.NDArray[np.float64], float]:
    """The stand-off pose on a brick's length axis: the point ``standoff`` metres from
    ``target_xy`` along ``axis`` (either sign: the brick's end that faces ``base_xy``), and the
    heading (rad) that faces the brick from there. Returns (goal_xy, heading)."""
    target = np.asarray(target_xy, dtype=np.float64)
    a = np.asarray(axis, dtype=np.float64)[:2]
    a = a / max(float(np.linalg.norm(a)), 1e-9)
    if float(np.dot(np.asarray(base_xy, dtype=np.float64) - target, a)) < 0:
        a = -a
    return target + standoff * a, float(np.arctan2(-a[1], -a[0]))


def approach_waypoint(base_xy: npt.ArrayLike, target_xy: npt.ArrayLike, axis: npt.ArrayLike, standoff: float,
                      config: StrategyConfig) -> tuple[npt.NDArray[np.float64], float, bool]:
    """Where to steer for on the way to :func:`standoff_pose`, so that the base comes in along
    the brick's axis and not across the neighbouring rows.

    On the axis (within ``config.align_lateral`` of it at the stand-off, within twice that
    from ``align_join`` behind it on; not past the stand-off): a carrot on the axis
    ``config.align_lookahead`` ahead of the base's projection (a heading to hold, not a point
    to reach: the speed comes from the distance left along the axis). Off it: the join point,
    on the axis ``config.align_join`` behind the stand-off, or further back so that the base
    joins at 45 degrees or steeper from where it is (the base drives to it straight and turns
    to the brick there: straight lines and turns on the spot, which a skid-steer base
    follows). Returns (point_xy, remaining, on_axis), remaining the path's length to the
    stand-off point (negative past it, on the axis)."""
    target = np.asarray(target_xy, dtype=np.float64)
    base = np.asarray(base_xy, dtype=np.float64)
    _, heading = standoff_pose(base, target, axis, standoff)
    a = -np.array([np.cos(heading), np.sin(heading)])  # from the brick towards the base's side
    along, across = along_across(target, a, base)
    lateral = abs(across)
    # the band widens to twice align_lateral with room ahead to steer back (hysteresis), and
    # narrows to align_lateral at the stand-off (a base stopped there off the axis rejoins it)
    band = config.align_lateral * (1.0 + float(np.clip((along - standoff) / max(config.align_join, 1e-9), 0.0, 1.0)))
    if lateral < band and along > standoff - config.align_capture:
        return target + (along - config.align_lookahead) * a, along - standoff, True
    joins_at = max(standoff + config.align_join, along - lateral)
    point = target + joins_at * a
    return point, float(np.linalg.norm(point - base)) + joins_at - standoff, False


class MotionController:
    """Commands the robot through its interface and counts the commands it sends."""

    def __init__(self, robot: RobotInterface, config: StrategyConfig) -> None:
        self.robot, self.cfg = robot, config
        self.commands_sent = 0  # every command goes through here (the guards' purity check counts them)

    def _drive(self, speed: float, turn_rate: float) -> None:
        self.commands_sent += 1
        self.robot.drive(speed, turn_rate)

    def set_arm(self, q: npt.ArrayLike) -> None:
        self.commands_sent += 1
        self.robot.set_arm(q)

    def set_magnet(self, on: bool) -> None:
        self.commands_sent += 1
        self.robot.set_magnet(on)

    # --- base --------------------------------------------------------------------------------
    def drive_to(self, s: Sensors, target_xy: npt.ArrayLike, standoff: float,
                 max_speed: Optional[float] = None, turn_only: Optional[float] = None) -> float:
        """Towards ``target_xy`` (odometry frame), stopping ``standoff`` short of it; turning
        to face it; at most ``max_speed`` (default the cruise speed); with ``turn_only`` (rad),
        turning on the spot while the target lies further than that aside (a skid-steer base
        driving on while it turns circles a near point; nearer, driving as without it).
        Returns the commanded speed."""
        d = np.asarray(target_xy, dtype=np.float64) - s.T_odom_base[:2, 3]
        bearing = wrap_angle(float(np.arctan2(d[1], d[0])) - planar_yaw(s.T_odom_base))
        remaining = float(np.linalg.norm(d)) - standoff
        top = self.cfg.cruise_speed if max_speed is None else min(self.cfg.cruise_speed, max_speed)
        speed = float(np.clip(planned_speed(remaining, self.cfg), -self.cfg.max_reverse, top))
        if turn_only is not None and abs(bearing) > turn_only:
            speed = 0.0
        speed *= max(0.0, np.cos(bearing))
        self._drive(speed, self.cfg.turn_gain * bearing)
        return speed

    def drive_to_pose(self, s: Sensors, target_xy: npt.ArrayLike, axis: npt.ArrayLike, standoff: float) -> float:
        """To the stand-off pose on the brick's length ``axis`` (:func:`standoff_pose`),
        arriving along the axis (:func:`approach_waypoint`); within ``config.align_capture`` of
        the stand-off point the base turns on the spot to face the brick, creeping onto the
        point. A join point behind the base and nearer than ``config.align_reverse`` is backed
        up to; one further behind is turned to on the spot. Returns the commanded speed."""
        c = self.cfg
        base, yaw = s.T_odom_base[:2, 3], planar_yaw(s.T_odom_base)
        goal, heading = standoff_pose(base, target_xy, axis, standoff)
        to_goal = goal - base
        if float(np.linalg.norm(to_goal)) < c.align_capture:
            error = wrap_angle(heading - yaw)
            ahead = float(to_goal[0] * np.cos(yaw) + to_goal[1] * np.sin(yaw))  # signed, along the base
            speed = float(np.clip(planned_speed(ahead, c), -c.max_reverse, c.cruise_speed)) * max(0.0, np.cos(error))
            self._drive(speed, c.turn_gain * error)
            return speed
        point, remaining, on_axis = approach_waypoint(base, target_xy, axis, standoff, c)
        d = point - base
        bearing = wrap_angle(float(np.arctan2(d[1], d[0])) - yaw)
        # Turn, then go: full speed facing the point, none beyond align_turn_only of bearing
        # (a base driving on while it turns circles a near point: skid steering understeers).
        share = float(np.clip((np.cos(bearing) - np.cos(c.align_turn_only)) / (1.0 - np.cos(c.align_turn_only)), 0.0, 1.0))
        if on_axis:  # along the axis to the stand-off (back, when past it)
            speed = float(np.clip(planned_speed(remaining, c), -c.max_reverse, c.cruise_speed)) * share
        elif np.cos(bearing) < 0:  # the join point behind the base
            if float(np.linalg.norm(d)) < c.align_reverse:  # near: back up to it
                speed = -min(c.max_reverse, planned_speed(float(np.linalg.norm(d)), c)) * abs(float(np.cos(bearing)))
                self._drive(speed, c.turn_gain * wrap_angle(bearing - np.pi))
                return speed
            speed = 0.0  # further: turn to it on the spot
        else:  # to the join point, stopping there
            speed = float(np.clip(planned_speed(float(np.linalg.norm(d)), c), 0.0, c.cruise_speed)) * share
        self._drive(speed, c.turn_gain * bearing)
        return speed

    def stop(self) -> float:
        self._drive(0.0, 0.0)
        return 0.0

    # --- arm ---------------------------------------------------------------------------------
    def look_at(self, s: Sensors, target: npt.ArrayLike, eye: Optional[tuple[float, float]] = None
                ) -> npt.NDArray[np.float64]:
        """The camera's look posture: the eye above and out from the shoulder, towards the
        target, looking at it. ``eye``: (out, up) in metres, else the config's (``eye_out``,
        ``eye_up``). Returns the joint angles commanded."""
        Tb = s.T_odom_base
        target = np.asarray(target, dtype=np.float64)
        shoulder = Tb[:3, :3] @ np.asarray(self.cfg.shoulder) + Tb[:3, 3]
        d = target - shoulder
        d_h = d[:2] / max(np.linalg.norm(d[:2]), 1e-6)
        out, up = eye if eye is not None else (self.cfg.eye_out, self.cfg.eye_up)
        eye = shoulder + np.array([out * d_h[0], out * d_h[1], up])
        q, _ = self.robot.kinematics.solve_ik(Tb, s.arm_q, eye, tool_axis=target - eye, yaw=0.0)
        self.set_arm(q)
        return q

    def grasp_solution(self, s: Sensors, point: npt.ArrayLike, yaw: float, turns: tuple[int, ...] = (0, 1, 2, 3)
                       ) -> tuple[npt.NDArray[np.float64], float, int]:
        """Joint angles that put the magnet, pointing down, at ``point``. The brick is the same
        turned by pi and the magnet is round: of the yaws ``yaw + k pi/2`` (k in ``turns``)
        that fit the plate, the one the arm reaches best (a yaw against the joint limits left
        the magnet 9-10 cm short in the first trials). Returns (q, position error, k)."""
        best = None
        for k in turns:
            q, err = self.robot.kinematics.solve_ik(s.T_odom_base, s.arm_q, point, yaw=yaw + k * np.pi / 2)
            if best is None or err < best[1]:
                best = (q, err, k)
        return best  # type: ignore[return-value]

    def magnet_position(self, s: Sensors) -> npt.NDArray[np.float64]:
        """The magnet face's centre in the odometry frame, from the odometry and the encoders."""
        return (s.T_odom_base @ self.robot.kinematics.T_base_magnet(s.arm_q))[:3, 3]

    def magnet_height(self, s: Sensors) -> float:
        return float(self.magnet_position(s)[2])

    def lift_solution(self, s: Sensors, yaw: float, rise: Optional[float] = None,
                      start: Optional[npt.ArrayLike] = None) -> npt.NDArray[np.float64]:
        """Straight up by ``rise`` (default ``lift``) from ``start`` (default where the magnet
        is), keeping the grasp yaw (the wrist must not roll with the brick on it)."""
        origin = self.magnet_position(s) if start is None else np.asarray(start, dtype=np.float64)
        p = origin + [0.0, 0.0, self.cfg.lift if rise is None else rise]
        q, _ = self.robot.kinematics.solve_ik(s.T_odom_base, s.arm_q, p, yaw=yaw)
        return q

    @staticmethod
    def settled(s: Sensors, q: Optional[npt.ArrayLike], tolerance: float) -> bool:
        return q is not None and bool(np.max(np.abs(s.arm_q - np.asarray(q))) < tolerance)
