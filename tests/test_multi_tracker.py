"""Many bricks at once (brickfit.MultiTracker) against the simulator's truth.

Scenes rendered 640x480 with Kinect-like noise; tolerances stated per test. The truth is the
simulator's: body poses and, for what is visible, its segmentation.
"""

from __future__ import annotations

import itertools

import pybullet

import numpy as np
import pytest

import brickfit
from brickfit.geometry import planar_transform
from brickfit.multi.assignment import INFEASIBLE, linear_sum_assignment
from brickfit.multi.scoring import Scorer, yaw_error
from brickfit.sim import BrickScene, KinectNoise, RgbdCamera, look_at
from brickfit.sim.stockpile import PILLAR_RGBA, occlusion_sequence

FRAMES = 6           # static frames per scene: the tracks are born after MultiConfig.birth_frames (3)
POSITION_TOL = 0.015  # m
YAW_TOL = np.radians(3.0)


def _bricks_on(scene, placed):
    """placed: [(colour, x, y, layer, yaw)] -> {body: colour}."""
    colours = {}
    for colour, x, y, layer, yaw in placed:
        b = brickfit.Brick.mbzirc(colour)
        body = scene.add_brick(b, planar_transform(x, y, (layer + 0.5) * b.height, yaw))
        colours[body] = colour
    return colours


def _track_static(scene, T_world_camera, frames=FRAMES, seed=0, camera=None):
    cam = camera or brickfit.CameraIntrinsics()
    rgbd = RgbdCamera(cam, noise=KinectNoise(), seed=seed)
    mt = brickfit.MultiTracker(cam)
    tracks, frame = [], None
    for k in range(frames):
        frame = rgbd.render(scene, T_world_camera, stamp=k / 30.0, segmentation=True)
        tracks = mt.update(frame.rgb, frame.depth, T_world_camera=frame.T_world_camera, stamp=frame.stamp)
    return mt, tracks, frame


def _nearest(track, frame, colours):
    """(error m, body) of the nearest brick of the track's colour."""
    T_world = {b: frame.T_world_camera @ frame.T_camera_brick[b] for b in colours}
    return min((float(np.linalg.norm(track.T_world_brick[:3, 3] - T_world[b][:3, 3])), b)
               for b, c in colours.items() if c == track.colour)


@pytest.mark.parametrize("yaw", [0.0, 0.4])
def test_two_touching_red_bricks_are_two_tracks(yaw):
    c, s = np.cos(yaw), np.sin(yaw)
    placed = [("red", 1.6 - k * 0.1005 * s, k * 0.1005 * c, 0, yaw) for k in (-1, 1)]  # side by side
    with BrickScene() as scene:
        colours = _bricks_on(scene, placed)
        _, tracks, frame = _track_static(scene, look_at([0.0, 0.0, 0.9], [1.6, 0.0, 0.1]))
    assert len(tracks) == 2
    matched = set()
    for tr in tracks:
        err, body = _nearest(tr, frame, colours)
        assert tr.valid and tr.colour == "red"
        assert err < POSITION_TOL, err
        assert yaw_error(tr.T_world_brick, frame.T_world_camera @ frame.T_camera_brick[body]) < YAW_TOL
        matched.add(body)
    assert matched == set(colours)  # one track per brick, not two on one


@pytest.mark.parametrize("dx, dy, dyaw", [(0.15, 0.201, 0.0),            # side by side, staggered by half
                                            (0.301, 0.1, 0.0),             # end to end, offset half a width
                                            (0.251, 0.05, np.pi / 2)])     # an L
def test_two_red_bricks_joined_at_a_step_are_two_valid_tracks(dx, dy, dyaw):
    """Joined so that their footprint is no rectangle, one part that no tiling fits unless the
    detector cuts it where it steps (MultiConfig.cut_steps): without the cut the end-to-end pair
    gave valid tracks 16 cm and 90 degrees off (bench/joined_bricks.py)."""
    yaw = 0.5
    c, s = np.cos(yaw), np.sin(yaw)
    placed = [("red", 1.6, 0.0, 0, yaw), ("red", 1.6 + c * dx - s * dy, s * dx + c * dy, 0, yaw + dyaw)]
    with BrickScene() as scene:
        colours = _bricks_on(scene, placed)
        _, tracks, frame = _track_static(scene, look_at([0.0, 0.0, 0.9], [1.6, 0.0, 0.1]))
    valid = [tr for tr in tracks if tr.valid]
    assert len(valid) == 2, tracks
    assert {_nearest(tr, frame, colours)[1] for tr in valid} == set(colours)
    for tr in valid:
        err, body = _nearest(tr, frame, colours)
        assert err < POSITION_TOL, err
        assert yaw_error(tr.T_world_brick, frame.T_world_camera @ frame.T_camera_brick[body]) < YAW_TOL


def test_a_brick_stacked_on_another_is_its_own_track():
    with BrickScene() as scene:
        colours = _bricks_on(scene, [("red", 1.6, 0.0, 0, 0.3), ("red", 1.6, 0.0, 1, 0.3)])
        _, tracks, frame = _track_static(scene, look_at([0.0, 0.3, 1.0], [1.6, 0.0, 0.2]))
    assert len(tracks) == 2
    heights = sorted(tr.T_world_brick[2, 3] for tr in tracks)
    assert heights == pytest.approx([0.1, 0.3], abs=POSITION_TOL)
    assert {_nearest(tr, frame, colours)[1] for tr in tracks} == set(colours)
    for tr in tracks:
        err, body = _nearest(tr, frame, colours)
        assert err < 0.03
        assert yaw_error(tr.T_world_brick, frame.T_world_camera @ frame.T_camera_brick[body]) < YAW_TOL
    assert any(tr.valid for tr in tracks)  # the top one at least: every face of it is seen


def test_a_half_hidden_brick_is_occluded_with_its_covariance_larger_along_the_hidden_length():
    """A red brick broadside (its length across the view), its left half behind a grey pillar.
    Seen whole, its length is fixed to millimetres; half hidden, the seen part cannot say where
    the hidden end is: the track is occluded and says so in its covariance along the length."""
    eye, target = [0.0, 0.0, 0.8], [1.8, 0.0, 0.1]
    seen = {}
    for hidden in (False, True):
        with BrickScene() as scene:
            colours = _bricks_on(scene, [("red", 1.8, 0.0, 0, np.pi / 2)])
            if hidden:
                # halfway to the brick, y in [0, 0.08]: the sight lines to the brick's +y half
                pillar = brickfit.Brick("pillar", 0.05, 0.08, 1.2, 20.0, brickfit.Brick.mbzirc("red").hsv)
                scene.add_brick(pillar, planar_transform(0.9, 0.04, 0.6, 0.0), rgba=PILLAR_RGBA)
            _, tracks, frame = _track_static(scene, look_at(eye, target), frames=FRAMES + 2)
        assert len(tracks) == 1, tracks
        seen[hidden] = (tracks[0], frame, colours)
    whole, half = seen[False][0], seen[True][0]
    assert whole.status == "tracked" and whole.valid
    assert whole.visible_fraction > 0.75
    assert half.status == "occluded"
    assert half.visible_fraction < whole.visible_fraction - 0.2
    # the brick frame's x is the length: far less sure of it half hidden, and less sure along it
    # than across it
    assert half.sigma[0] > 3.0 * whole.sigma[0]
    assert half.sigma[0] > 3.0 * half.sigma[1]
    if half.valid:  # trusted only if every direction is fixed; then it must be right
        assert _nearest(half, seen[True][1], seen[True][2])[0] < 0.03


@pytest.mark.parametrize("occluder", ["pillar", "red"])
def test_a_brick_hidden_for_a_second_comes_back_with_its_identity(occluder):
    """Hidden wholly for a second by a grey pillar, or by a stack of four other red bricks
    (the colour joins them in the image, the depth parts them), the brick is back with its old
    identity within 3 frames of being half visible again."""
    seq = occlusion_sequence(seed=3, hidden_s=1.0, occluder=occluder)
    cam = brickfit.CameraIntrinsics()
    mt = brickfit.MultiTracker(cam)
    scorer = Scorer(cam, seq.colours)
    body = next(iter(seq.colours))  # the hidden one
    ids_before, back_at, half_again, hidden_frames = set(), None, None, 0
    was_hidden, half_visible, good = False, 0, 0
    for k, frame in enumerate(seq):
        tracks = mt.update(frame.rgb, frame.depth, T_world_camera=frame.T_world_camera, stamp=frame.stamp)
        vis = scorer.add(frame, tracks)[body]
        matched = scorer.matches[-1][body]  # the id of the (not coasting) track on it, or None
        if vis >= 0.5:  # the tolerance on the hidden brick itself (10 mm, 3 degrees)
            half_visible += 1
            T_truth = frame.T_world_camera @ frame.T_camera_brick[body]
            good += any(t.id == matched and t.valid and np.linalg.norm(t.T_world_brick[:3, 3] - T_truth[:3, 3]) <= 0.010
                        and yaw_error(t.T_world_brick, T_truth) <= YAW_TOL for t in tracks)
        if vis == 0.0:
            was_hidden = True
            hidden_frames += 1
        if not was_hidden:
            ids_before |= {matched} - {None}
        elif vis >= 0.5:
            half_again = k if half_again is None else half_again
            if back_at is None and matched is not None:
                back_at = k
                assert matched in ids_before
    seq.close()
    assert len(ids_before) == 1
    assert hidden_frames >= 25  # about a second at 30 Hz, wholly hidden
    assert back_at is not None and half_again is not None
    assert back_at <= half_again + 3  # back within 3 frames of being half visible again
    r = scorer.result  # over every brick in view (the stack's too)
    assert r.identity_switches == 0 and r.wrong_valid == 0
    assert good >= 0.9 * half_visible


def test_an_empty_scene_and_broken_frames_give_no_tracks():
    cam = brickfit.CameraIntrinsics()
    mt = brickfit.MultiTracker(cam)
    with BrickScene() as scene:
        rgbd = RgbdCamera(cam, noise=KinectNoise())
        for k in range(FRAMES):
            f = rgbd.render(scene, look_at([0, 0, 0.9], [1.5, 0, 0]), stamp=k / 30.0)
            assert mt.update(f.rgb, f.depth, T_world_camera=f.T_world_camera, stamp=f.stamp) == []
    # a brick with no depth at all, then all NaN: seen by colour, nothing to fit: no track, no crash
    with BrickScene() as scene:
        _bricks_on(scene, [("red", 1.5, 0.0, 0, 0.0)])
        f = RgbdCamera(cam, noise=None).render(scene, look_at([0, 0, 0.9], [1.5, 0, 0]))
    for k, depth in enumerate((np.zeros_like(f.depth), np.full_like(f.depth, np.nan))):
        assert mt.update(f.rgb, depth, T_world_camera=f.T_world_camera, stamp=1.0 + k) == []


def test_colours_never_swap():
    """Four bricks of the four colours apart, all in view: every track is of its brick's colour."""
    placed = [("red", 1.7, -0.6, 0, 0.0), ("green", 2.0, -0.05, 0, 0.1), ("blue", 2.15, 0.55, 0, -0.1),
              ("orange", 2.9, 0.2, 0, np.pi / 2)]
    with BrickScene() as scene:
        colours = _bricks_on(scene, placed)
        _, tracks, frame = _track_static(scene, look_at([0.0, 0.0, 1.4], [2.5, 0.1, 0.0]))
    assert len(tracks) == 4
    for tr in tracks:
        if tr.valid:  # a pose that leaves a direction free may lie anywhere along it: only valid ones
            assert _nearest(tr, frame, colours)[0] < 0.03
    # the orange brick, 1.8 m long broadside 2.9 m away, its ends seen at 1.5 cm of depth noise:
    # tracked, its length not always trusted (at 3.5 m it flickers in and out: not tested)
    assert {t.colour for t in tracks} == {"red", "green", "blue", "orange"}
    assert {t.colour for t in tracks if t.valid} >= {"red", "green", "blue"}


def test_bad_inputs_name_the_argument():
    cam = brickfit.CameraIntrinsics()
    with pytest.raises(TypeError, match="camera"):
        brickfit.MultiTracker("camera")
    with pytest.raises(TypeError, match="bricks"):
        brickfit.MultiTracker(cam, bricks=brickfit.Brick.mbzirc("red"))
    with pytest.raises(TypeError, match=r"bricks\[1\]"):
        brickfit.MultiTracker(cam, bricks=[brickfit.Brick.mbzirc("red"), "green"])
    bad = brickfit.MultiConfig()
    bad.birth_frames = 0
    with pytest.raises(ValueError, match="birth_frames"):
        brickfit.MultiTracker(cam, config=bad)
    mt = brickfit.MultiTracker(cam)
    rgb, depth = np.zeros((480, 640, 3), np.uint8), np.ones((480, 640), np.float32)
    with pytest.raises(ValueError, match="rgb"):
        mt.update(rgb[:, :, 0], depth)
    with pytest.raises(ValueError, match="depth"):
        mt.update(rgb, depth[:100])
    with pytest.raises(ValueError, match="T_world_camera"):
        mt.update(rgb, depth, T_world_camera=np.eye(3))
    mt.update(rgb, depth, stamp=1.0)
    with pytest.raises(ValueError, match="stamp"):
        mt.update(rgb, depth, stamp=0.5)
    mt.reset()
    assert mt.update(rgb, depth, stamp=0.5) == []


def test_the_assignment_is_the_cheapest_one():
    rng = np.random.default_rng(5)
    for shape in [(3, 3), (2, 5), (5, 2), (4, 4), (1, 3)]:
        for _ in range(30):
            cost = rng.uniform(0, 10, shape)
            cost[rng.uniform(size=shape) < 0.3] = INFEASIBLE
            pairs = linear_sum_assignment(cost)
            assert len({i for i, _ in pairs}) == len(pairs) == len({j for _, j in pairs})
            assert all(cost[i, j] < INFEASIBLE for i, j in pairs)
            # brute force: the most pairs, then the least cost
            n, m = shape
            best = (0, 0.0)
            for perm in itertools.permutations(range(max(n, m)), min(n, m)):
                ps = [(i, j) for i, j in (zip(range(n), perm) if n <= m else zip(perm, range(m)))
                      if cost[i, j] < INFEASIBLE]
                key = (len(ps), -sum(cost[i, j] for i, j in ps))
                best = max(best, key)
            got = (len(pairs), -sum(cost[i, j] for i, j in pairs))
            assert got[0] == best[0] and got[1] == pytest.approx(best[1])
    assert linear_sum_assignment(np.zeros((0, 3))) == []
    with pytest.raises(ValueError, match="cost"):
        linear_sum_assignment(np.full((2, 2), np.nan))


def test_a_moved_brick_is_not_trusted_at_its_old_place_then_found_at_its_new_one():
    """The matching step: a settled track whose brick is moved 8 cm (pushed by the arm, say)
    leaves the detections out (not trusted, its identity kept) until five in a row restart it
    where the brick now is."""
    cam = brickfit.CameraIntrinsics()
    rgbd = RgbdCamera(cam, noise=KinectNoise(), seed=1)
    mt = brickfit.MultiTracker(cam)
    T_wc = look_at([0.0, 0.0, 0.9], [1.6, 0.0, 0.1])
    with BrickScene() as scene:
        body = scene.add_brick(brickfit.Brick.mbzirc("red"), planar_transform(1.6, 0.0, 0.1, 0.3))
        for k in range(8):
            f = rgbd.render(scene, T_wc, stamp=k / 30.0)
            tracks = mt.update(f.rgb, f.depth, T_world_camera=T_wc, stamp=f.stamp)
        assert len(tracks) == 1 and tracks[0].valid
        first = tracks[0].id
        pybullet.resetBasePositionAndOrientation(body, [1.6, 0.08, 0.1], pybullet.getQuaternionFromEuler([0, 0, 0.3]),
                                                 physicsClientId=scene.client)
        seen = []
        for k in range(8, 20):
            f = rgbd.render(scene, T_wc, stamp=k / 30.0)
            tracks = mt.update(f.rgb, f.depth, T_world_camera=T_wc, stamp=f.stamp)
            seen.append(tracks)
    truth = np.array([1.6, 0.08, 0.1])
    for tracks in seen:
        assert [t.id for t in tracks] == [first]  # one track, its identity kept
        tr = tracks[0]
        if tr.valid:  # trusted only where the brick is
            assert np.linalg.norm(tr.T_world_brick[:3, 3] - truth) < POSITION_TOL
    assert not seen[0][0].valid  # the first frame after the move: left out
    assert seen[-1][0].valid  # restarted where the brick is


def test_the_labeller_finds_every_colour_from_python():
    lab = brickfit.ColourLabeller([brickfit.Brick.mbzirc(c).hsv for c in brickfit.COLOURS])
    rgb = np.full((60, 80, 3), 110, np.uint8)
    rgb[10:30, 10:40] = (217, 20, 20)
    rgb[35:55, 50:70] = (25, 64, 217)
    comps = lab.label(rgb, step=1, min_samples=5)
    assert [(c.colour, c.samples, c.bbox) for c in comps] == [(0, 600, (10, 10, 30, 20)), (2, 400, (50, 35, 20, 20))]
    codes = lab.codes()
    assert codes.shape == (60, 80) and codes[20, 20] == 1 and codes[40, 60] == 3 and codes[0, 0] == 0
    depth = np.full((60, 80), 1.5, np.float32)
    cam = brickfit.CameraIntrinsics(fx=80, fy=80, cx=39.5, cy=29.5, width=80, height=60)
    pts, interior, pixels, normals = lab.points(0, depth, cam)
    assert pts.shape == (600, 3) and pts[:, 2] == pytest.approx(1.5)
    assert interior.sum() == 28 * 18  # the border samples are not interior
    assert np.all(normals[interior & (np.abs(normals).sum(axis=1) > 0)][:, 2] < -0.99)
    with pytest.raises(ValueError, match="step"):
        lab.label(rgb, step=0)
    with pytest.raises(ValueError, match="component"):
        lab.points(5, depth, cam)
    with pytest.raises(ValueError, match="windows"):
        brickfit.ColourLabeller([])


def test_the_association_pre_gate_leaves_out_only_pairs_the_gate_rejects():
    # |r|^2 > gate^2 trace(S) implies r' S^-1 r > gate^2 for any positive definite S (the
    # bound the C++ association (multi_target.cpp) uses before solving): on random covariances and residuals
    # every pair the bound leaves out is one the gate rejects.
    rng = np.random.default_rng(11)
    gate = 3.0
    left_out = 0
    for _ in range(2000):
        A = rng.normal(size=(3, 3)) * rng.uniform(0.001, 0.2)
        S = A @ A.T + np.eye(3) * 1e-6
        r = rng.normal(size=3) * rng.uniform(0.01, 2.0)
        if r @ r > gate**2 * np.trace(S):
            left_out += 1
            assert float(r @ np.linalg.solve(S, r)) > gate**2
    assert left_out > 100  # the bound does leave pairs out


def test_face_support_needs_the_face_on_the_cameras_side():
    """A box's fit fixes it along an axis only where that axis's camera-facing vertical face
    was seen: the top face alone leaves x and y free (the box slides under its interior
    samples), a far face does not count."""
    face_support = brickfit._core.face_support
    rng = np.random.default_rng(0)
    size = (0.3, 0.2, 0.2)
    T = planar_transform(2.0, 0.0, 0.1, 0.3)
    eye = np.array([0.0, 1.0, 0.9])  # on the box's +y side (and -x)
    top = np.column_stack([rng.uniform(-0.13, 0.13, 200), rng.uniform(-0.08, 0.08, 200), np.full(200, 0.1)])
    plus_y = np.column_stack([rng.uniform(-0.13, 0.13, 40), np.full(40, 0.1), rng.uniform(-0.09, 0.06, 40)])
    minus_y = plus_y * [1, -1, 1]

    def world(P):
        return P @ T[:3, :3].T + T[:3, 3]

    def normals(P, n):
        return np.tile(T[:3, :3] @ np.asarray(n, float), (len(P), 1))

    assert face_support(T, size, world(top), normals(top, [0, 0, 1]), eye) == (False, False)
    P = np.vstack([top, plus_y])
    N = np.vstack([normals(top, [0, 0, 1]), normals(plus_y, [0, 1, 0])])
    assert face_support(T, size, world(P), N, eye) == (False, True)
    P = np.vstack([top, minus_y])  # the face turned away from the eye: not seen, not counted
    N = np.vstack([normals(top, [0, 0, 1]), normals(minus_y, [0, -1, 0])])
    assert face_support(T, size, world(P), N, eye) == (False, False)
    minus_x = np.column_stack([np.full(40, -0.15), rng.uniform(-0.08, 0.08, 40), rng.uniform(-0.09, 0.06, 40)])
    P = np.vstack([top, plus_y, minus_x])  # the end face towards the eye (-x) too
    N = np.vstack([normals(top, [0, 0, 1]), normals(plus_y, [0, 1, 0]), normals(minus_x, [-1, 0, 0])])
    assert face_support(T, size, world(P), N, eye) == (True, True)


def test_the_footprint_split_names_its_bad_arguments():
    red = brickfit.Brick.mbzirc("red")
    pts, nrm = np.zeros((5, 3)), np.zeros((5, 3))
    with pytest.raises(ValueError, match="points_world"):
        brickfit._core.split_footprint([[0.0, 0.0], [1.0]], nrm, red)  # ragged
    with pytest.raises(ValueError, match="points_world"):
        brickfit._core.split_footprint(np.full((5, 3), np.nan), nrm, red)
    with pytest.raises(ValueError, match="normals_world"):
        brickfit._core.split_footprint(pts, np.zeros((4, 3)), red)
    with pytest.raises(ValueError, match="at_border"):
        brickfit._core.split_footprint(pts, nrm, red, at_border=[[1], [1, 2]])
    with pytest.raises(ValueError, match="eye_world"):
        brickfit._core.split_footprint(pts, nrm, red, eye_world=[1.0, 2.0])
    with pytest.raises(ValueError, match="extent"):
        brickfit._core.brick_count(float("nan"), 0.2)


@pytest.mark.parametrize("eye_y", [1.0, 0.5, -0.4, -0.8])
def test_a_row_of_touching_bricks_seen_from_its_side_is_placed_brick_by_brick(eye_y):
    """Four red bricks side by side, end-on to a camera 2.5 m off and to one side (the
    stockpile case): the middle bricks show neither side face, the far side is hidden, yet every
    brick is valid within the issue's 10 mm and 3 degrees (1.0-1.6 cm off across the row at two
    of these four views, with a claimed 2 mm, before the fit was trusted only along the faces it
    saw)."""
    placed = [("red", 2.5, -0.3 + k * 0.201, 0, 0.05) for k in range(4)]
    with BrickScene() as scene:
        colours = _bricks_on(scene, placed)
        _, tracks, frame = _track_static(scene, look_at([0.0, eye_y, 0.9], [2.5, 0.0, 0.1]), frames=8)
    assert len(tracks) == 4
    matched = set()
    for tr in tracks:
        err, body = _nearest(tr, frame, colours)
        assert tr.valid, tr
        assert err < 0.010, (err, tr.T_world_brick[:3, 3])
        assert yaw_error(tr.T_world_brick, frame.T_world_camera @ frame.T_camera_brick[body]) < YAW_TOL
        matched.add(body)
    assert matched == set(colours)


def test_the_gates_mahalanobis_distance_is_exact_and_refuses_a_broken_covariance():
    _mahalanobis3 = brickfit._core.mahalanobis3
    rng = np.random.default_rng(1)
    A = rng.normal(size=(3, 3))
    S = A @ A.T + 0.1 * np.eye(3)
    r = rng.normal(size=3)
    assert _mahalanobis3(S, r) == pytest.approx(float(r @ np.linalg.solve(S, r)), rel=1e-12)
    # not positive definite: no pair, without a warning (pytest turns warnings into errors)
    assert _mahalanobis3(np.array([[1.0, 2.0, 0.0], [2.0, 1.0, 0.0], [0.0, 0.0, 1.0]]), r) == float("inf")
    assert _mahalanobis3(np.full((3, 3), np.nan), r) == float("inf")


def test_the_cores_multi_target_calls_name_their_bad_arguments():
    """Ragged or out-of-range input to the C++ association and fits is a ValueError naming the
    argument, never a crash."""
    core = brickfit._core
    with pytest.raises(ValueError, match="cost"):
        core.linear_sum_assignment([[1.0, 2.0], [3.0]])
    t = core.MultiTargetTracker([(0.3, 0.2, 0.2)], core.MultiTargetConfig())
    eye, cov = np.eye(4)[None], np.eye(6)[None] * 1e-4
    with pytest.raises(ValueError, match="colours"):
        t.associate([5], eye, cov, [1.0], [1.0], [1.0], 0.0)
    with pytest.raises(ValueError, match="T_world_brick"):
        t.associate([0], [[[1.0, 2.0], [3.0]]], cov, [1.0], [1.0], [1.0], 0.0)
    with pytest.raises(ValueError, match="covariance"):
        t.associate([0], eye, np.eye(5)[None], [1.0], [1.0], [1.0], 0.0)
    t.associate([0], eye, cov, [1.0], [1.0], [1.0], 0.0)  # well formed: fine
    red = brickfit.Brick.mbzirc("red")
    pts = np.zeros((4, 3), np.float32)
    pts[:, 2] = 2.0
    world, normals = np.zeros((4, 3)), np.zeros((4, 3))
    part = (np.arange(4), 0, 0.0, (0.0, 0.0), (0.3, 0.2), True, 1, 1, (False,) * 4)
    args = (np.ones(4), 1.0, np.arange(4), world, normals)
    cfg = core.PartFitConfig()
    cam = brickfit.CameraIntrinsics()
    core.fit_parts(pts, *args, [(part, None, False)], red, cam, np.eye(4), cfg)  # well formed: fine
    with pytest.raises(ValueError, match=r"parts\[0\]"):
        core.fit_parts(pts, *args, [(part[:5], None, False)], red, cam, np.eye(4), cfg)
    with pytest.raises(ValueError, match=r"parts\[0\].layer"):
        core.fit_parts(pts, *args, [((part[0], "one") + part[2:], None, False)], red, cam, np.eye(4), cfg)
    with pytest.raises(ValueError, match=r"parts\[0\]"):
        core.fit_parts(pts, *args, [(part[:6] + (20000, 20000, part[8]), None, False)], red, cam, np.eye(4), cfg)
    bad = pts.copy()
    bad[1, 0] = np.nan
    with pytest.raises(ValueError, match="points_camera"):
        core.fit_parts(bad, *args, [(part, None, False)], red, cam, np.eye(4), cfg)
    far = world.copy()
    far[0, 0] = 1e300
    with pytest.raises(ValueError, match="points_world"):
        core.fit_parts(pts, np.ones(4), 1.0, np.arange(4), far, normals, [(part, None, False)], red, cam, np.eye(4), cfg)
