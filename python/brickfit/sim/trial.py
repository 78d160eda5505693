"""One grasp trial in lockstep simulation: the world, the robot's interface, the scoring.

Simulation time is what the trial's times are measured in (physics at 240 Hz, the camera and
the strategy at 30 Hz); a seed fixes everything random. The strategy gets a
:class:`SimRobotInterface`, which exposes the robot and its camera but not the world: only the
runner reads the brick's true pose, to score.
"""

from __future__ import annotations

import time as wallclock
from dataclasses import asdict, dataclass
from typing import Any, Optional

import numpy as np
import pybullet

import brickfit
from brickfit.sim.camera import RgbdCamera
from brickfit.sim.robot import Robot
from brickfit.sim.scene import BrickScene, brick_on_ground
from brickfit.strategy.grasp import GraspStrategy, StrategyConfig

PHYSICS_HZ = 240


@dataclass
class TrialConfig:
    seed: int = 0
    strategy: str = "nonstop"        # "paper" | "nonstop"
    colour: str = "red"
    distance: tuple[float, float] = (1.5, 2.5)    # m, brick ahead of the base
    lateral: float = 0.4              # m, +- offset
    yaw_deg: float = 90.0             # +- brick yaw
    prior_error: float = 0.3          # m, at most, on the prior location given to the robot
    width: int = 640
    height: int = 480
    fps: float = 30.0
    timeout: float = 25.0             # s of simulation time
    renderer: str = "auto"
    # The strategy's commands (the tracker's output) act only after its measured compute time
    # (wall clock) has passed in simulation time: what a slow tracker costs.
    delay_by_compute: bool = False


def scaled_intrinsics(width: int, height: int) -> brickfit.CameraIntrinsics:
    """The Kinect-like camera (fx = fy = 525 px at 640 px wide) at another resolution."""
    f = 525.0 * width / 640
    return brickfit.CameraIntrinsics(fx=f, fy=f, cx=(width - 1) / 2, cy=(height - 1) / 2,
                                     width=width, height=height)


class SimRobotInterface:
    """The robot as the strategy sees it (see brickfit.strategy.grasp.RobotInterface)."""

    def __init__(self, robot: Robot, camera: RgbdCamera, control_dt: float) -> None:
        self._robot, self._camera, self._dt = robot, camera, control_dt
        self.time = 0.0
        self._frame: Optional[tuple] = None
        self._hold_commands = False  # queue motion commands until _release_commands() (runner only)
        self._queued: list = []

    def T_world_base(self):
        return self._robot.T_world_base()

    def drive(self, speed: float, turn_rate: float) -> None:
        self._command(lambda: self._robot.drive(speed, turn_rate, self._dt))

    def set_arm(self, q) -> None:
        q = np.array(q, dtype=np.float64)
        self._command(lambda: self._robot.set_arm(q))

    def _command(self, fn) -> None:
        if self._hold_commands:
            self._queued.append(fn)
        else:
            fn()

    def _release_commands(self) -> None:
        self._hold_commands = False
        for fn in self._queued:
            fn()
        self._queued.clear()

    def arm_settled(self, q, tolerance: float = 0.03) -> bool:
        return bool(np.max(np.abs(self._robot.arm_angles() - np.asarray(q))) < tolerance)

    def solve_ik(self, p_world, tool_axis_world=(0.0, 0.0, -1.0), yaw: float = 0.0):
        return self._robot.solve_ik(p_world, tool_axis_world, yaw, iterations=60)

    def T_world_magnet(self):
        return self._robot.T_world_link("magnet_face")

    def magnet(self, on: bool) -> bool:
        if not on:
            self._robot.magnet_off()
            return False
        # The magnet grips whatever plate its face is on; the strategy is not told which brick.
        return any(self._robot.magnet_on(b) for b in self._robot.scene.bricks)

    def latest_frame(self):
        frame, self._frame = self._frame, None
        return frame

    def _capture(self) -> None:
        f = self._camera.render(self._robot.scene, self._robot.T_world_camera(), stamp=self.time)
        self._frame = self._camera_frame = (f.rgb, f.depth, f.T_world_camera, f.stamp)


def run_trial(cfg: TrialConfig, strategy_config: StrategyConfig = StrategyConfig(),
              record_frames: bool = False) -> dict[str, Any]:
    """Runs one trial and scores it against the truth. Returns a JSON-ready record."""
    rng = np.random.default_rng(cfg.seed)
    brick = brickfit.Brick.mbzirc(cfg.colour)
    dist = rng.uniform(*cfg.distance)
    lateral = rng.uniform(-cfg.lateral, cfg.lateral)
    yaw = np.radians(rng.uniform(-cfg.yaw_deg, cfg.yaw_deg))
    err_dir = rng.uniform(0, 2 * np.pi)
    err_len = cfg.prior_error * np.sqrt(rng.uniform())
    prior = np.array([dist, lateral]) + err_len * np.array([np.cos(err_dir), np.sin(err_dir)])
    intr = scaled_intrinsics(cfg.width, cfg.height)
    scene = BrickScene(renderer=cfg.renderer)  # type: ignore[arg-type]
    pybullet.setTimeStep(1.0 / PHYSICS_HZ, physicsClientId=scene.client)
    body = scene.add_brick(brick, brick_on_ground(brick, dist, lateral, yaw), plate=0.8)
    robot = Robot(scene)
    control_dt = 1.0 / cfg.fps
    iface = SimRobotInterface(robot, RgbdCamera(intr, seed=cfg.seed, renderer=cfg.renderer), control_dt)
    strategy = GraspStrategy(cfg.strategy, iface, brick, prior, intr,
                             StrategyConfig(**{**asdict(strategy_config), "trial_timeout": cfg.timeout}))
    steps_per_tick = int(round(PHYSICS_HZ / cfg.fps))
    stopped_s, t_attach, lifted_since, success, offset = 0.0, None, None, False, None
    frames = []
    wall0 = wallclock.perf_counter()
    stage = "search"
    steps = 0  # physics steps so far: simulation time is steps / PHYSICS_HZ
    tick = 0
    while steps <= cfg.timeout * PHYSICS_HZ:
        iface.time = steps / PHYSICS_HZ
        iface._capture()
        iface._hold_commands = cfg.delay_by_compute
        t0 = wallclock.perf_counter()
        stage = strategy.tick()
        compute = wallclock.perf_counter() - t0
        if record_frames and tick % 3 == 0:  # 10 frames per simulated second, after the tracker ran
            frames.append((iface.time, iface._camera_frame[0], strategy.tracker.mask(), strategy.T_world_brick,
                           iface._camera_frame[2]))
        tick += 1
        # With delay_by_compute the commands act only once the strategy's measured compute time
        # has passed in simulation time, and the next frame waits for it (the thesis's slow loop).
        delay = int(np.ceil(compute * PHYSICS_HZ)) if cfg.delay_by_compute else 0
        step_count = max(steps_per_tick, delay)
        for k in range(step_count):
            if k == delay:
                iface._release_commands()
            pybullet.stepSimulation(physicsClientId=scene.client)
        iface._release_commands()
        steps += step_count
        if robot.base_speed() < 0.02:
            stopped_s += step_count / PHYSICS_HZ
        now = steps / PHYSICS_HZ
        if robot.held == body and t_attach is None:
            t_attach = now
            T_world_brick = scene.T_world_brick(body)
            face = robot.T_world_link("magnet_face")[:3, 3]
            offset = (np.linalg.inv(T_world_brick) @ np.append(face, 1.0))[:3] - [0, 0, brick.height / 2]
        z = scene.T_world_brick(body)[2, 3]
        if robot.held == body and z >= brick.height / 2 + 0.10:
            lifted_since = now if lifted_since is None else lifted_since
            if now - lifted_since >= 1.0:
                success = True
                break
        else:
            lifted_since = None
        if stage in ("done", "failed"):
            if stage == "failed" or success:
                break
    wall = wallclock.perf_counter() - wall0
    scene.close()
    tracker_s = strategy.log.tracker_s
    record = {
        "seed": cfg.seed, "strategy": cfg.strategy, "colour": cfg.colour, "success": success,
        "final_stage": stage, "time_to_grasp_s": t_attach, "sim_time_s": steps / PHYSICS_HZ,
        "delay_by_compute": cfg.delay_by_compute,
        "time_base_stopped_s": stopped_s,
        "final_offset_m": None if offset is None else [float(v) for v in offset],
        "final_offset_norm_m": None if offset is None else float(np.linalg.norm(offset[:2])),
        "tracker_estimates_per_s": float(1.0 / np.median(tracker_s)) if tracker_s else None,
        "tracker_valid_share": float(np.mean(strategy.log.valid)) if strategy.log.valid else 0.0,
        "reinitialisations": strategy.log.reinitialisations,
        "brick": {"distance_m": dist, "lateral_m": lateral, "yaw_rad": float(yaw)},
        "prior_error_m": float(err_len), "wall_s": wall,
        "firings": [{"t": f.time, "transition": f.transition} for f in strategy.net.log],
        "trace": {"t": strategy.log.t, "distance_est_m": strategy.log.distance_est,
                  "speed_cmd_m_s": strategy.log.base_speed_cmd},
    }
    if record_frames:
        record["_frames"] = frames
    return record
