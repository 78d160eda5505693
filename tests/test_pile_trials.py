"""Grasp trials in a stockpile: the strategy picks the nearest free brick of the target's
colour, top layer first, out of an MBZIRC-like pile with the multi-brick tracker, and the
truth checks that it took that colour and disturbed no neighbour (brickfit.trials.pile)."""

from __future__ import annotations

import numpy as np
import pybullet
import pytest

import brickfit
from brickfit.cli import main
from brickfit.geometry import planar_transform
from brickfit.sim.scene import BrickScene, pybullet_from_transform
from brickfit.strategy.pile_perception import lies_on, preferred
from brickfit.trials import TrialConfig, run_trial
from brickfit.trials.pile import PileTruth
from brickfit.trials.scenario import Scenario
from brickfit.trials.scoring import LIFT_HEIGHT, Score

RED = brickfit.Brick.mbzirc("red")


def test_a_brick_lies_on_another_only_above_its_footprint():
    below = planar_transform(2.0, 0.0, 0.1, 0.3)
    assert lies_on(planar_transform(2.0, 0.0, 0.3, 0.3), below, RED)
    assert not lies_on(planar_transform(2.0, 0.21, 0.3, 0.3), below, RED)  # beside it, one layer up
    assert not lies_on(planar_transform(2.0, 0.0, 0.1, 0.3), below, RED)   # the same height
    # along its length (0.3 m, turned by 0.3 rad) it still lies on it 0.1 m off centre
    assert lies_on(planar_transform(2.0 + 0.1 * np.cos(0.3), 0.1 * np.sin(0.3), 0.3, 0.3), below, RED)


def test_the_top_layer_comes_first_then_the_nearest():
    ground_near, ground_far = planar_transform(1.0, 0.0, 0.1, 0.0), planar_transform(2.0, 0.0, 0.1, 0.0)
    top_far, top_farther = planar_transform(2.0, 0.5, 0.3, 0.0), planar_transform(2.5, 0.5, 0.3, 0.0)
    assert preferred([ground_near, ground_far], (0.0, 0.0), RED) == 0
    assert preferred([ground_near, top_farther, ground_far, top_far], (0.0, 0.0), RED) == 3


def test_the_pile_puts_the_target_row_where_the_scenario_says_and_knows_the_free_bricks():
    cfg = TrialConfig(seed=7, scene="stockpile", colour="red")
    scenario = Scenario.sample(cfg)
    scene = BrickScene(renderer="tiny")
    try:
        pile = PileTruth(scene, scenario, cfg)
        reds = [b for b, c in pile.pile.colours.items() if c == "red"]
        assert len(reds) == 6 and len(pile.pile.colours) == 14
        first_layer = [b for b in reds if pile.pile.layers[b] == 0]
        centre = np.mean([pile.start[b][:2, 3] for b in first_layer], axis=0)
        assert centre == pytest.approx([scenario.distance, scenario.lateral], abs=0.01)
        # two of the four on the ground carry a brick each: four are free (two on top, two below)
        free = pile.free()
        assert len(free) == 4 and sum(pile.pile.layers[b] for b in free) == 2
        intended = pile.intended((0.0, 0.0))
        assert intended in free and pile.pile.layers[intended] == 1  # the top layer first
        # the pile stands: a second of physics moves no brick
        for _ in range(240):
            pybullet.stepSimulation(physicsClientId=scene.client)
        out = pile.outcome(None, None, (0.0, 0.0))
        assert out["picked"] is None and out["neighbours_moved"] == 0 and out["neighbours_max_moved_m"] < 2e-3
        # a brick taken and dropped 10 cm away is the taken one, dropped, not a disturbed neighbour
        T = pile.start[intended].copy()
        T[0, 3] += 0.10
        pybullet.resetBasePositionAndOrientation(intended, *pybullet_from_transform(T), physicsClientId=scene.client)
        # the strategy named it: its estimate 3 cm off the brick's centre, in an odometry frame
        # 0.5 m and 0.2 rad off the world's
        T_world_odom = planar_transform(0.5, -0.2, 0.0, 0.2)
        estimate = pile.start[intended].copy()
        estimate[:3, 3] += [0.03, 0.0, 0.0]
        named = pile.named(np.linalg.inv(T_world_odom) @ estimate, T_world_odom)
        assert named is not None and named["body"] == intended and named["error_m"] == pytest.approx(0.03, abs=1e-9)
        assert pile.named(None, T_world_odom) is None
        out = pile.outcome(None, intended, (0.0, 0.0), named)
        assert out["picked"] == {"colour": "red", "layer": 1, "free": True, "intended": True, "named": True,
                                 "dropped": True}
        assert out["named"] == {"colour": "red", "layer": 1, "error_m": pytest.approx(0.03, abs=1e-9)}
        assert out["neighbours_moved"] == 0
        # a neighbour named, the intended one taken: not the named brick
        other = next(b for b in free if b != intended)
        assert not pile.outcome(None, intended, (0.0, 0.0), pile.named(pile.start[other], np.eye(4)))["picked"]["named"]
        # the same brick moved but not taken: a neighbour disturbed
        out = pile.outcome(None, None, (0.0, 0.0))
        assert out["neighbours_moved"] == 1 and out["disturbed"][0]["moved_m"] == pytest.approx(0.10, abs=2e-3)
    finally:
        scene.close()


def test_a_second_layer_brick_is_up_only_when_lifted_above_where_it_rested():
    score = Score(RED)
    magnet = np.eye(4)
    resting = planar_transform(2.0, 0.0, 0.3, 0.0)  # on a brick of the first layer
    for k in range(40):  # held, not lifted, for well over LIFT_HOLD
        score.update(k / 30, 1 / 30, True, resting, magnet, 0.0, rest_z=0.3)
    assert not score.success(40 / 30)
    lifted = planar_transform(2.0, 0.0, 0.3 + LIFT_HEIGHT + 0.01, 0.0)
    for k in range(40, 80):
        score.update(k / 30, 1 / 30, True, lifted, magnet, 0.0, rest_z=0.3)
    assert score.success(80 / 30)


def test_a_stockpile_trial_picks_a_free_red_brick_and_leaves_its_neighbours():
    r = run_trial(TrialConfig(seed=1, strategy="nonstop", scene="stockpile", colour="red",
                              width=320, height=240, timeout=20.0))
    assert r["scene"] == "stockpile"
    assert r["success"], r["reason"]
    assert r["picked"]["colour"] == "red" and r["picked"]["free"] and r["picked"]["named"]
    assert r["named"]["colour"] == "red" and r["named"]["error_m"] < 0.03
    assert r["neighbours_moved"] == 0 and r["neighbours_max_moved_m"] < 0.02
    assert r["target_choices"] >= 1


def test_the_target_is_only_for_a_stockpile(capsys):
    with pytest.raises(SystemExit):
        main(["trials", "--target", "red", "--n", "1"])
    assert "--target: only with --scene stockpile" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["trials", "--scene", "stockpile", "--target", "red", "--colour", "blue", "--n", "1"])
    assert "give one of them" in capsys.readouterr().err
    with pytest.raises(ValueError, match="scene: expected"):
        TrialConfig(scene="wall")


class _ScriptedTracker:
    """A stand-in for the multi-brick tracker: returns the tracks it is given for each frame."""

    def __init__(self) -> None:
        self.tracks: list[brickfit.Track] = []
        self.times: dict[str, float] = {}
        self.bricks = [brickfit.Brick.mbzirc(c) for c in brickfit.COLOURS]

    def update(self, rgb, depth, T_world_camera, stamp):
        return list(self.tracks)

    def reset(self) -> None:
        self.tracks = []


def _track(id_: int, colour: str, x: float, y: float, valid: bool, z: float = 0.1) -> brickfit.Track:
    T = planar_transform(x, y, z, 0.0)
    return brickfit.Track(id_, colour, valid, T, T, np.eye(6) * 1e-6, "tracked" if valid else "occluded",
                          1.0, 0.0, 5)


def test_the_pile_estimator_drops_a_chosen_brick_that_stays_invalid_far_away_but_not_near():
    """A chosen track seen but never valid again is given up after lost_timeout while the camera
    is further than 1 m (it held the robot in the search for good), and kept nearer (partial
    views there are expected); only the target's colour is chosen, though every colour is tracked."""
    from brickfit.strategy.interface import CameraFrame
    from brickfit.strategy.pile_perception import PileEstimator
    from brickfit.strategy.config import StrategyConfig
    cfg = StrategyConfig()
    camera = brickfit.CameraIntrinsics()
    rgb, depth = np.zeros((480, 640, 3), np.uint8), np.zeros((480, 640), np.float32)
    for camera_x, expect_switch in ((0.0, True), (1.5, False)):  # the chosen brick 2.1 m, 0.94 m from the eye
        est = PileEstimator(camera, brickfit.Brick.mbzirc("green"), cfg)
        assert [b.name for b in est.tracker.bricks] == list(brickfit.COLOURS)  # every colour tracked
        est.tracker = _ScriptedTracker()
        T_odom_camera = planar_transform(camera_x, 0.0, 0.9, 0.0)
        red_nearer = _track(9, "red", camera_x + 0.5, -0.5, True)
        near, far = _track(1, "green", 2.0, 0.0, True), _track(2, "green", 2.2, 0.3, True)
        est.tracker.tracks = [red_nearer, near, far]
        est.update(CameraFrame(rgb, depth, T_odom_camera, 0.0), 0.0)
        assert est.target_id == 1  # the nearer green, not the red
        near_invalid = _track(1, "green", 2.0, 0.0, False)
        est.tracker.tracks = [red_nearer, near_invalid, far]
        t = 0.0
        while t < cfg.lost_timeout + 0.5:
            t += 1.0 / 30
            est.update(CameraFrame(rgb, depth, T_odom_camera, t), t)
        assert est.target_id == (2 if expect_switch else 1), camera_x


def test_a_brick_beside_a_stacked_one_is_taken_last():
    """Three green bricks side by side (along y), one more on the first: of the two free ground
    bricks the one beside the stack is not taken while the other is there (lifting it drags the
    stacked brick up), and the stacked brick itself, higher, comes first."""
    from brickfit.strategy.pile_perception import PileEstimator, beside_higher
    from brickfit.strategy.config import StrategyConfig
    sizes = {b.name: b for b in (brickfit.Brick.mbzirc(c) for c in brickfit.COLOURS)}
    under, beside, apart = (_track(k, "green", 2.0, 0.2 * k, True) for k in range(3))
    top = _track(3, "green", 2.0, 0.0, True, z=0.3)
    tracks = [under, beside, apart, top]
    assert beside_higher(beside, tracks, sizes) and beside_higher(under, tracks, sizes)
    assert not beside_higher(apart, tracks, sizes) and not beside_higher(top, tracks, sizes)
    est = PileEstimator(brickfit.CameraIntrinsics(), brickfit.Brick.mbzirc("green"), StrategyConfig())
    est.tracker = _ScriptedTracker()
    camera_xy = np.array([0.0, 0.2])  # nearest to the one beside the stack
    assert est._best_free(tracks, camera_xy).id == 3  # the top layer first
    top_unseen = _track(3, "green", 2.0, 0.0, False, z=0.3)  # not valid (not to be taken), still there
    assert est._best_free([under, beside, apart, top_unseen], camera_xy).id == 2  # not beside the stack
    assert est._best_free([under, beside, top_unseen], camera_xy).id == 1  # nothing else free: beside it is
    assert est._best_free([under, beside, apart], camera_xy).id == 1  # no stack: the nearest


def test_a_stockpile_target_out_of_the_arms_reach_is_refused():
    for colour in ("blue", "orange"):
        with pytest.raises(ValueError, match=f"colour: expected one of .*red.*green.* got '{colour}'"):
            TrialConfig(scene="stockpile", colour=colour)
    TrialConfig(scene="single", colour="blue")  # a lone blue brick is within reach
