"""One wall build in lockstep simulation (as a grasp trial, brickfit.trials.loop: physics at
240 Hz, the camera and the strategy at 30 Hz, every random draw fixed by the seed), scored
against the truth: where each released brick came to rest against its slot.
"""

from __future__ import annotations

import sys
import time as wallclock
from dataclasses import dataclass, field, replace
from typing import Any, Callable, Optional

import numpy as np
import pybullet

from brickfit.geometry import planar_yaw, require_number, wrap_angle
from brickfit.sim.camera import RgbdCamera
from brickfit.sim.kinematics import ArmKinematics
from brickfit.sim.robot import Robot
from brickfit.sim.scene import BrickScene
from brickfit.sim.wall import WallPattern, mbzirc_pattern
from brickfit.strategy import StrategyConfig
from brickfit.strategy.wall_policy import WallConfig, WallPolicy
from brickfit.trials.interface import SimRobotInterface
from brickfit.trials.loop import PHYSICS_HZ, _apply, sense
from brickfit.trials.odometry import WheelOdometry
from brickfit.trials.scenario import scaled_intrinsics
from brickfit.wallbuild.arena import Arena, build_arena, slot_in_world

POSITION_TOLERANCE = 0.03   # m, in the ground plane: a brick within this of its slot is laid to the pattern
YAW_TOLERANCE = float(np.radians(2.0))
ON_SLOT = 0.10              # m: a released brick resting further from its slot (or off its layer) is not placed
LAYER_TOLERANCE = 0.02      # m in height
UPRIGHT_TOLERANCE = float(np.radians(10.0))  # its z axis this near the vertical (either way up)


@dataclass(frozen=True)
class BuildConfig:
    """One build: ``seed`` fixes the pattern (when none is given), the arena and the noise."""

    seed: int = 0
    layers: int = 1
    pattern: Optional[WallPattern] = None     # default: MBZIRC's rule for ``layers``, no orange
    distance: float = 5.0                     # m, piles to the wall
    width: int = 640
    height: int = 480
    fps: float = 30.0
    odometry_drift: float = 0.01
    time_per_brick: float = 90.0              # s of simulation time the build may take per brick
    renderer: str = "auto"
    sight: bool = False                       # WallConfig.sight: the look from the approach point (docs/wall.md)

    def __post_init__(self) -> None:
        require_number(self.time_per_brick, "time_per_brick", 5.0, 3600.0)
        require_number(self.odometry_drift, "odometry_drift", 0.0, 0.5)
        if not isinstance(self.layers, int) or isinstance(self.layers, bool) or not 1 <= self.layers <= 5:
            raise ValueError(f"layers: expected a whole number from 1 to 5, got {self.layers!r}")
        if self.pattern is not None and any(self.pattern.orange):
            raise ValueError(f"pattern.orange: expected 0 orange bricks in every layer (the orange segment is not "
                             f"built, docs/wall.md), got {list(self.pattern.orange)}")

    def wall_pattern(self) -> WallPattern:
        if self.pattern is not None:
            return self.pattern
        p = mbzirc_pattern(self.seed, self.layers)
        return WallPattern(p.layers, (0,) * len(p.layers))


@dataclass
class Release:
    job: int
    body: int
    time: float


@dataclass
class Truth:
    """What the loop watches: which brick the magnet let go of, when, for which job."""

    releases: list[Release] = field(default_factory=list)
    drops: list[dict[str, Any]] = field(default_factory=list)
    held: Optional[int] = None

    def update(self, now: float, held: Optional[int], policy: WallPolicy) -> None:
        if self.held is not None and held is None:
            stage = policy.stage()
            if stage in ("release", "withdraw"):
                self.releases.append(Release(policy.job, self.held, now))
            else:
                self.drops.append({"t": now, "stage": stage, "job": policy.job})
        self.held = held


def score_bricks(arena: Arena, truth: Truth, start: float = 0.0) -> list[dict[str, Any]]:
    """Per job of the plan: the brick released for it (the last one), its resting pose against the
    slot: ``position_error_m`` (ground plane), ``height_error_m``, ``yaw_error_rad`` (modulo pi),
    ``placed`` (resting on its slot, upright: within ON_SLOT, LAYER_TOLERANCE, UPRIGHT_TOLERANCE), ``within_tolerance``
    (POSITION_TOLERANCE and YAW_TOLERANCE), ``time_s`` since the previous release."""
    last = {r.job: r for r in truth.releases}
    out, previous = [], start
    for k, slot in enumerate(arena.slots):
        entry: dict[str, Any] = {"job": k, "colour": slot.colour, "layer": slot.layer, "index": slot.index,
                                 "placed": False, "within_tolerance": False}
        r = last.get(k)
        if r is not None:
            T = arena.scene.T_world_brick(r.body)
            T_slot = slot_in_world(arena, slot)
            W = np.linalg.inv(arena.T_world_wall) @ T  # the brick in the wall frame, for the top view
            e = T[:3, 3] - T_slot[:3, 3]
            d = wrap_angle(planar_yaw(T) - planar_yaw(T_slot))
            yaw_err = abs(wrap_angle(2 * d) / 2)
            pos = float(np.hypot(e[0], e[1]))
            colour_ok = arena.colours.get(r.body) == slot.colour
            # upright: the section is square, so a brick rolled a quarter turn would pass the height
            upright = bool(abs(T[2, 2]) > np.cos(UPRIGHT_TOLERANCE))
            placed = bool(colour_ok and upright and pos <= ON_SLOT and abs(e[2]) <= LAYER_TOLERANCE)
            entry.update({"placed": placed, "position_error_m": pos, "height_error_m": float(e[2]),
                          "yaw_error_rad": float(yaw_err), "upright": upright, "time_s": r.time - previous, "released_at_s": r.time,
                          "brick_colour": arena.colours.get(r.body),
                          "within_tolerance": bool(placed and pos <= POSITION_TOLERANCE and yaw_err <= YAW_TOLERANCE),
                          "rest_xy": [float(T[0, 3]), float(T[1, 3])], "rest_yaw": float(planar_yaw(T)),
                          "rest_wall_xy": [float(W[0, 3]), float(W[1, 3])], "rest_wall_yaw": float(planar_yaw(W))})
            previous = r.time
        out.append(entry)
    return out


def run_build(cfg: BuildConfig, wall: Optional[WallConfig] = None, strategy_config: Optional[StrategyConfig] = None,
              video: Optional[str] = None, check_guards: bool = False,
              observer: Optional[Callable[[WallPolicy], None]] = None, progress: bool = False,
              rerun_save: Optional[str] = None) -> dict[str, Any]:
    """Runs one build and scores it. Returns a JSON-ready record (docs/wall.md). ``video``: an
    AVI of it (brickfit.wallbuild.film); ``rerun_save``: an .rrd recording of it
    (brickfit.wallbuild.view; the .[rerun] extra)."""
    pattern = cfg.wall_pattern()
    intr = scaled_intrinsics(cfg.width, cfg.height)
    scene = BrickScene(renderer=cfg.renderer)  # type: ignore[arg-type]
    kinematics = ArmKinematics()
    robot: Optional[Robot] = None
    film: Any = None
    view: Any = None
    try:
        pybullet.setTimeStep(1.0 / PHYSICS_HZ, physicsClientId=scene.client)
        arena = build_arena(scene, pattern, cfg.seed, cfg.distance)
        jobs = arena.jobs()
        timeout = cfg.time_per_brick * len(jobs)
        robot = Robot(scene)
        rng = np.random.default_rng([cfg.seed, 32])
        camera = RgbdCamera(intr, seed=int(rng.integers(2**31)), renderer=cfg.renderer)
        odometry = WheelOdometry(robot.T_world_base(), cfg.odometry_drift, np.random.default_rng(int(rng.integers(2**31))))
        iface = SimRobotInterface(kinematics)
        sc = replace(strategy_config or StrategyConfig(), trial_timeout=timeout)
        if cfg.sight:
            wall = replace(wall or WallConfig(), sight=True)
        policy = WallPolicy(iface, intr, jobs, arena.T_map_wall, arena.pile_xy_map, sc, wall, check_guards)
        if video is not None:
            from brickfit.wallbuild.film import BuildFilm

            try:
                film = BuildFilm(video, scene, intr, arena, cfg.fps, cfg.renderer)
            except OSError as e:
                sys.stderr.write(f"warning: seed {cfg.seed}: {e}; the build runs without its video\n")
        if rerun_save is not None:
            from brickfit.viewer import RerunView
            from brickfit.wallbuild.view import BuildView

            view = BuildView(RerunView(f"brickfit wall {cfg.seed}", False, rerun_save), arena, intr)
        truth = Truth()
        control_dt = 1.0 / cfg.fps
        steps_per_tick = int(round(PHYSICS_HZ / cfg.fps))
        steps, stage, last_stage = 0, "select", ""
        wall0 = wallclock.perf_counter()
        while steps <= timeout * PHYSICS_HZ:
            now = steps / PHYSICS_HZ
            f, _, _ = sense(robot, odometry, camera, scene, iface, now, policy.wants_frame())
            stage = policy.tick()
            if observer is not None:
                observer(policy)
            if film is not None:
                film.add(now, f, robot, stage, policy)
            if view is not None:
                view.add(steps // steps_per_tick, now, f, robot, stage, policy)
            if progress and stage != last_stage:
                sys.stderr.write(f"  seed {cfg.seed} t={now:6.1f} s brick {policy.job + 1}/{len(jobs)}: {stage}\n")
                last_stage = stage
            commands = iface.take_commands()
            for k in range(steps_per_tick):
                if k == 0:
                    _apply(robot, commands, control_dt)
                pybullet.stepSimulation(physicsClientId=scene.client)
            robot.update_magnet()
            steps += steps_per_tick
            now = steps / PHYSICS_HZ
            truth.update(now, robot.held, policy)
            if stage in ("built", "failed"):
                break
        wall_s = wallclock.perf_counter() - wall0
        bricks = score_bricks(arena, truth)
        placed = [b for b in bricks if b["placed"]]
        odo_error, odo_heading = odometry.error(robot.T_world_base())
        record: dict[str, Any] = {
            "seed": cfg.seed, "layers": len(pattern.layers), "pattern": pattern.to_json(),
            "bricks_requested": len(jobs), "bricks_placed": len(placed),
            "bricks_within_tolerance": sum(b["within_tolerance"] for b in bricks),
            "complete": stage == "built" and len(placed) == len(jobs),
            "final_stage": stage, "reason": policy.reason, "retries_used": policy.net.marking.get("retries_used", 0),
            "sim_time_s": now, "wall_s": wall_s, "odometry_drift": cfg.odometry_drift, "sight": policy.wall.sight,
            "odometry_error_m": odo_error, "odometry_heading_error_rad": odo_heading,
            "distance_driven_m": odometry.distance_driven,
            "bricks": bricks, "drops": truth.drops,
            "failures": ([] if stage == "built" else [{"stage": stage, "job": policy.job, "reason": policy.reason}]),
            "placements_measured": [{"job": p.job, "colour": p.colour, "measured_error_m": p.measured_error_m,
                                     "measured_yaw_error_rad": p.measured_yaw_error_rad, "adjusted": p.adjusted,
                                     "survey": p.survey}
                                    for p in policy.placements],
            "firings": [{"t": f.time, "transition": f.transition} for f in policy.net.log],
            "video_frames": None if film is None else film.frames,
            "rerun_images": None if view is None else view.images,
        }
        return record
    finally:
        if film is not None:
            film.close()
        if view is not None:
            view.view.close()
        if robot is not None:
            robot.close()
        kinematics.close()
        scene.close()
