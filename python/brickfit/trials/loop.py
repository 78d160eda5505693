"""One grasp trial in lockstep simulation: physics at 240 Hz, the camera and the strategy at
30 Hz, everything random fixed by the trial's seed. Times are simulation time.

Each control step: the true robot's sensors are read (odometry with drift, encoders, the
magnet's contact, a rendered frame whose camera pose is given in the odometry frame) and
published to the strategy's interface; the strategy ticks; its queued commands are applied
(after its measured compute time with ``delay_by_compute``); the physics steps; the truth is
scored.
"""

from __future__ import annotations

import sys
import time as wallclock
from dataclasses import replace
from typing import Any, Callable, Optional

import numpy as np
import pybullet

import brickfit
from brickfit.sim.camera import RgbdCamera
from brickfit.sim.faults import painted_foam
from brickfit.sim.kinematics import ArmKinematics
from brickfit.sim.robot import Robot
from brickfit.sim.scene import PLATE_SHARE, BrickScene, brick_on_ground
from brickfit.strategy import GraspPolicy, StrategyConfig, make_strategy
from brickfit.strategy.interface import CameraFrame, Sensors
from brickfit.trials.interface import ArmTarget, Command, Drive, MagnetSwitch, SimRobotInterface
from brickfit.trials.odometry import WheelOdometry
from brickfit.trials.pile import NEIGHBOUR_MOVED, PILE_LIFT_SPEED, PileTruth, pile_align, pile_standoff
from brickfit.trials.scenario import Scenario, TrialConfig, scaled_intrinsics
from brickfit.trials.scoring import Score

PHYSICS_HZ = 240
HOLD_AFTER_DONE = 0.25  # s the loop goes on after the strategy says done, before scoring


def _frozen(a: np.ndarray) -> np.ndarray:
    """A read-only copy: what the strategy gets shares no memory with the simulator."""
    out = np.array(a, copy=True)
    out.setflags(write=False)
    return out


def _apply(robot: Robot, commands: list[Command], dt: float) -> None:
    for c in commands:
        if isinstance(c, Drive):
            robot.drive(c.speed, c.turn_rate, dt)
        elif isinstance(c, ArmTarget):
            robot.set_arm(c.q)
        elif isinstance(c, MagnetSwitch):
            robot.set_magnet(c.on)


def sense(robot: Robot, odometry: WheelOdometry, camera: RgbdCamera, scene: BrickScene, iface: SimRobotInterface,
          now: float, wants_frame: bool) -> tuple[Any, np.ndarray, np.ndarray]:
    """One step's sensing: the odometry advanced, the camera rendered when the strategy reads
    a frame (else None), the snapshot published to the strategy's interface. Returns (frame,
    T_world_camera, T_odom_camera). Shared by the grasp trials and the wall builds."""
    T_world_base = robot.T_world_base()
    T_odom_base = odometry.update(T_world_base)
    T_world_camera = robot.T_world_camera()
    f = camera.render(scene, T_world_camera, stamp=now) if wants_frame else None
    T_odom_camera = T_odom_base @ np.linalg.inv(T_world_base) @ T_world_camera
    iface.publish(Sensors(now, _frozen(T_odom_base), _frozen(robot.arm_angles()), robot.magnet_switched_on,
                          robot.magnet_contact(), None if f is None else
                          CameraFrame(_frozen(f.rgb), _frozen(f.depth), _frozen(T_odom_camera), now)))
    return f, T_world_camera, T_odom_camera


def run_trial(cfg: TrialConfig, strategy_config: Optional[StrategyConfig] = None, video: Optional[str] = None,
              check_guards: bool = False, observer: Optional[Callable[[GraspPolicy], None]] = None,
              rerun: bool = False, rerun_save: Optional[str] = None) -> dict[str, Any]:
    """Runs one trial and scores it against the truth. Returns a JSON-ready record. ``video``:
    a path for the trial on film (brickfit.trials.film: every frame, the wrist camera with the
    mask and the fit beside a third-person view; the record's ``video_frames`` counts them).
    ``rerun`` / ``rerun_save``: the trial in a rerun viewer / an .rrd file (brickfit.viewer).
    ``check_guards`` makes the net verify that no guard changes the strategy's state;
    ``observer`` is called with the strategy after each of its steps (for tests and tools)."""
    scenario = Scenario.sample(cfg)
    brick = brickfit.Brick.mbzirc(cfg.colour)
    intr = scaled_intrinsics(cfg.width, cfg.height)
    scene = BrickScene(renderer=cfg.renderer)  # type: ignore[arg-type]
    kinematics = ArmKinematics()  # the strategy's own model of the arm, apart from the simulated robot
    robot: Optional[Robot] = None
    film: Any = None
    view: Any = None
    try:
        pybullet.setTimeStep(1.0 / PHYSICS_HZ, physicsClientId=scene.client)
        pile: Optional[PileTruth] = None
        taken: Optional[int] = None  # in a pile, the last brick the magnet held
        if cfg.scene == "stockpile":
            pile = PileTruth(scene, scenario, cfg)
            body = pile.intended((0.0, 0.0))  # the one to take, for the film and the score
        else:
            body = scene.add_brick(brick, brick_on_ground(brick, scenario.distance, scenario.lateral, scenario.yaw),
                                   plate=PLATE_SHARE)
        robot = Robot(scene)
        camera = RgbdCamera(intr, seed=scenario.seeds["camera"], renderer=cfg.renderer,
                            appearance=painted_foam() if cfg.appearance == "painted" else None)
        odometry = WheelOdometry(robot.T_world_base(), cfg.odometry_drift,
                                 np.random.default_rng(scenario.seeds["odometry"]))
        iface = SimRobotInterface(kinematics)
        sc = replace(strategy_config or StrategyConfig(), trial_timeout=cfg.timeout)
        if pile is not None and strategy_config is None:  # the pile's defaults (brickfit.trials.pile)
            standoff = pile_standoff(brick)
            # the aligned approach for the nonstop strategy only: the paper strategy looks at a
            # fixed point ahead of the base, which the turns to the join point would lose
            sc = replace(sc, lift_speed=PILE_LIFT_SPEED, standoff=standoff,
                         align=cfg.strategy == "nonstop" and pile_align(cfg.colour),
                         stop_distance=max(sc.stop_distance, standoff + sc.observe_margin))
        strategy = make_strategy(cfg.strategy, iface, brick, scenario.prior_xy, intr, sc, check_guards, cfg.scene)
        score = Score(brick)
        control_dt = 1.0 / cfg.fps
        steps_per_tick = int(round(PHYSICS_HZ / cfg.fps))
        video_error = None
        if video is not None:
            from brickfit.trials.film import TrialFilm, third_person_pose

            try:
                film = TrialFilm(video, scene, intr, brick,
                                 third_person_pose(robot.T_world_base(), scene.T_world_brick(body)), cfg.fps, cfg.renderer)
            except OSError as e:  # no video is not a failed trial
                video_error = str(e)
                sys.stderr.write(f"warning: seed {cfg.seed}: {e}; the trial runs without its video\n")
        if rerun or rerun_save:
            from brickfit.trials.film import TrialView
            from brickfit.viewer import RerunView

            view = TrialView(RerunView(f"brickfit trial {cfg.seed}", rerun, rerun_save), robot, brick, body, scene, intr)
        film_camera = RgbdCamera(intr, noise=None, renderer=cfg.renderer) if (film or view) else None
        steps, tick, stage, end_at, frames_rendered = 0, 0, "search", None, 0
        named: Optional[dict[str, Any]] = None  # in a pile, the brick the last descent aimed at
        wall0 = wallclock.perf_counter()
        while steps <= cfg.timeout * PHYSICS_HZ:
            now = steps / PHYSICS_HZ
            # The camera renders only for a step that reads its frame (GraspPolicy.wants_frame).
            # Up to the first step it skips, the images and their noise are those the camera
            # gave when it rendered every step; after a skip (a retry searching again) the noise
            # differs, as its generator did not advance over the skipped steps.
            f, T_world_camera, T_odom_camera = sense(robot, odometry, camera, scene, iface, now,
                                                     strategy.wants_frame())
            frames_rendered += f is not None
            t0 = wallclock.perf_counter()
            previous, stage = stage, strategy.tick()
            compute = wallclock.perf_counter() - t0
            if pile is not None and stage == "descend" and previous != "descend":
                named = pile.named(strategy.estimator.T_odom_brick, T_world_camera @ np.linalg.inv(T_odom_camera))
            if observer is not None:
                observer(strategy)
            if film is not None or view is not None:  # every step, after the tracker ran
                # a step the strategy did not read is filmed by a camera of its own (no noise),
                # so that filming leaves the trial's camera, and the trial, as they are
                shown = f if f is not None else film_camera.render(scene, T_world_camera, stamp=now)
                mask = strategy.estimator.mask() if f is not None else None
                T = strategy.estimator.T_odom_brick
                T_camera_brick = None if T is None else np.linalg.inv(T_odom_camera) @ T
                if film is not None:
                    film.add(now, shown, mask, T_camera_brick, stage, cfg.seed)
                if view is not None:
                    view.add(tick, now, shown, mask, strategy, stage, T_odom_camera)
            tick += 1
            # With delay_by_compute the commands act only once the strategy's measured compute
            # time has passed in simulation time, and the next frame waits for it.
            commands = iface.take_commands()
            delay = int(np.ceil(compute * PHYSICS_HZ)) if cfg.delay_by_compute else 0
            step_count = max(steps_per_tick, delay + 1)  # the commands are applied at step `delay`
            for k in range(step_count):
                if k == delay:
                    _apply(robot, commands, control_dt)
                pybullet.stepSimulation(physicsClientId=scene.client)
            robot.update_magnet()
            steps += step_count
            now = steps / PHYSICS_HZ
            if pile is not None and robot.held is not None:
                body = taken = robot.held  # in a pile, whichever brick the magnet took is scored
            score.update(now, step_count / PHYSICS_HZ, robot.held == body, scene.T_world_brick(body),
                         robot.T_world_link("magnet_face"), robot.base_speed(),
                         None if pile is None else float(pile.start[body][2, 3]))
            if stage == "failed":
                break
            if stage == "done":
                end_at = now + HOLD_AFTER_DONE if end_at is None else end_at
                if now >= end_at:
                    break
        wall = wallclock.perf_counter() - wall0
        odo_error, odo_heading = odometry.error(robot.T_world_base())
        success = score.success(now)
        est = strategy.estimator
        record: dict[str, Any] = {
            "seed": cfg.seed, "seeds": scenario.seeds, "strategy": cfg.strategy, "colour": cfg.colour,
            "scene": cfg.scene,
            "success": success, **strategy.outcome(), "strategy_says_done": stage == "done",
            "time_to_attach_s": score.time_to_attach, "time_to_first_attach_s": score.first_attach,
            "time_to_lift_s": score.up_since if success else None, "sim_time_s": now,
            "delay_by_compute": cfg.delay_by_compute, "odometry_drift": cfg.odometry_drift,
            "appearance": cfg.appearance,
            "odometry_error_m": odo_error, "odometry_heading_error_rad": odo_heading,
            "distance_driven_m": odometry.distance_driven, "time_base_stopped_s": score.stopped_s,
            "final_offset_m": None if score.offset is None else [float(v) for v in score.offset],
            "final_offset_norm_m": None if score.offset is None else float(np.linalg.norm(score.offset[:2])),
            "tracker_estimates_per_s": float(1.0 / np.median(est.tracker_s)) if est.tracker_s else None,
            "tracker_valid_share": float(np.mean(est.valid)) if est.valid else 0.0,
            "frames_rendered": frames_rendered, "control_steps": tick,
            "reinitialisations": est.reinitialisations,
            "brick": {"distance_m": scenario.distance, "lateral_m": scenario.lateral, "yaw_rad": scenario.yaw},
            "prior_error_m": scenario.prior_error, "wall_s": wall,
            "firings": [{"t": f.time, "transition": f.transition} for f in strategy.net.log],
            "trace": {"t": strategy.log.t, "distance_est_m": strategy.log.distance_est,
                      "speed_cmd_m_s": strategy.log.base_speed_cmd},
        }
        if pile is not None:
            record.update(pile.outcome(robot.held, taken, (0.0, 0.0), named))
            record["target_choices"] = est.choices
            picked = record["picked"]
            if success and (picked is None or picked["colour"] != cfg.colour):
                success, record["reason"] = False, "lifted a brick of another colour"
            elif success and record["neighbours_moved"]:
                success = False
                record["reason"] = (f"{record['neighbours_moved']} neighbour(s) moved more than "
                                    f"{NEIGHBOUR_MOVED * 100:.0f} cm")
            record["success"] = success
        if not success and not record["reason"]:
            record["reason"] = "the strategy said done but the brick was not held up" if stage == "done" else \
                f"trial time out in {stage}"
        record["video_frames"] = None if film is None else film.frames
        if video_error is not None:
            record["video_error"] = video_error
        return record
    finally:
        if film is not None:  # a trial that raised is the one to watch: its video is finished too
            film.close()
        if view is not None:
            view.view.close()
        if robot is not None:
            robot.close()
        kinematics.close()
        scene.close()
