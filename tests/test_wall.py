"""The MBZIRC wall's arena and pattern (brickfit.sim.wall): the layer rule, the pattern file's
bad inputs, the slots' geometry, and a base that no brick's colour window takes."""

from __future__ import annotations

import json
from collections import Counter

import numpy as np
import pytest

import brickfit
from brickfit.geometry import planar_transform
from brickfit.sim.camera import RgbdCamera, look_at
from brickfit.sim.scene import BrickScene
from brickfit.sim.wall import (BASE_THICKNESS, SEGMENT_LENGTH, SEGMENT_WIDTH, WallPattern, add_wall_base,
                               load_pattern, mbzirc_pattern, slots)


def test_the_mbzirc_rule_gives_45_bricks_each_layer_4_red_2_green_1_blue():
    p = mbzirc_pattern(seed=3)
    assert len(p.layers) == 5 and p.orange == (2,) * 5 and p.bricks_requested == 45
    for layer in p.layers:
        assert Counter(layer) == {"red": 4, "green": 2, "blue": 1}
    assert mbzirc_pattern(seed=3) == p
    assert len({mbzirc_pattern(seed=s).layers for s in range(8)}) > 1  # the order is seeded
    assert mbzirc_pattern(seed=0, layers=1).bricks_requested == 9
    with pytest.raises(ValueError, match="layers: expected"):
        mbzirc_pattern(layers=0)


@pytest.mark.parametrize("text, message", [
    ("not json", "not JSON"),
    ('[1, 2]', "expected an object"),
    ('{"layers": [], "orange": []}', r"\.layers: expected a non-empty list"),
    ('{"layers": [["red"]]}', r"\.orange: expected a list of 1 counts"),
    ('{"layers": [["red", "pink"]], "orange": [0]}', r"\.layers\[0\]\[1\]: expected one of"),
    ('{"layers": [["orange"]], "orange": [0]}', r"orange bricks go to the orange segment"),
    ('{"layers": [["blue", "blue", "blue", "blue"]], "orange": [0]}', r"\.layers\[0\]: expected bricks no longer"),
    ('{"layers": [["red"]], "orange": [3]}', r"\.orange\[0\]: expected a whole number of orange bricks from 0 to 2"),
    ('{"layers": [["red"]], "orange": [1], "colour": "x"}', "unexpected field"),
])
def test_a_bad_pattern_file_is_named_with_its_field(tmp_path, text, message):
    f = tmp_path / "pattern.json"
    f.write_text(text)
    with pytest.raises(ValueError, match=message) as e:
        load_pattern(f)
    assert "pattern.json" in str(e.value)


def test_a_pattern_file_round_trips_and_a_missing_one_is_named(tmp_path):
    p = mbzirc_pattern(seed=1, layers=2)
    f = tmp_path / "p.json"
    f.write_text(json.dumps(p.to_json()))
    assert load_pattern(f) == p
    with pytest.raises(ValueError, match="cannot read it"):
        load_pattern(tmp_path / "none.json")
    with pytest.raises(ValueError, match=r"pattern\.layers\[0\]\[0\]"):
        WallPattern((("purple",),), (0,))
    with pytest.raises(ValueError, match="pattern: expected layers as sequences"):
        WallPattern((5,), (0,))  # type: ignore[arg-type]
    assert WallPattern((("red",),), (np.int64(1),)).bricks_requested == 2


def test_every_slot_lies_on_its_segment_and_no_two_of_a_layer_overlap():
    p = mbzirc_pattern(seed=2)
    ss = slots(p)
    assert len(ss) == p.bricks_requested
    for s in ss:
        b = brickfit.Brick.mbzirc(s.colour)
        T = s.T_base_brick
        assert T[2, 3] == pytest.approx(BASE_THICKNESS + (s.layer + 0.5) * b.height)
        ends = [T[:2, 3] + sign * b.length / 2 * T[:2, 0] for sign in (-1, 1)]
        lo, hi = ((0, 0), (SEGMENT_LENGTH, SEGMENT_WIDTH)) if s.segment == "rgb" else \
            ((0, SEGMENT_WIDTH), (SEGMENT_WIDTH, SEGMENT_WIDTH + SEGMENT_LENGTH))
        for e in ends:
            assert lo[0] - 1e-9 <= e[0] <= hi[0] + 1e-9 and lo[1] - 1e-9 <= e[1] <= hi[1] + 1e-9
    for layer in range(5):
        for segment in ("rgb", "orange"):
            row = sorted((s for s in ss if s.layer == layer and s.segment == segment),
                         key=lambda s: s.T_base_brick[0, 3] + s.T_base_brick[1, 3])
            for a, b in zip(row, row[1:]):  # end to end, touching, not overlapping
                gap = np.linalg.norm(b.T_base_brick[:2, 3] - a.T_base_brick[:2, 3])
                half = (brickfit.Brick.mbzirc(a.colour).length + brickfit.Brick.mbzirc(b.colour).length) / 2
                assert gap == pytest.approx(half, abs=1e-9)
    assert [s.colour for s in ss if s.layer == 0 and s.segment == "rgb"] == list(p.layers[0])


def test_the_base_is_seen_but_taken_for_no_brick():
    scene = BrickScene(renderer="tiny")
    try:
        T_world_base = planar_transform(2.0, -0.2, 0.0, 0.0)
        bodies = add_wall_base(scene, T_world_base)
        assert len(bodies) == 2
        cam = brickfit.CameraIntrinsics(fx=131.25, fy=131.25, cx=79.5, cy=59.5, width=160, height=120)
        frame = RgbdCamera(cam, noise=None, renderer="tiny").render(
            scene, look_at([0.0, 0.0, 1.2], [2.5, 0.0, 0.0]), segmentation=True)
        on_base = np.isin(frame.segmentation, bodies)
        assert on_base.sum() > 200  # the base is in view ...
        ground = ~on_base & (frame.depth > 0)
        base_colour = frame.rgb[on_base].mean(axis=0)
        assert np.abs(base_colour - frame.rgb[ground].mean(axis=0)).max() > 40  # ... and stands out
        for colour in brickfit.COLOURS:
            assert not brickfit.segment(frame.rgb, brickfit.Brick.mbzirc(colour)).found, colour
        with pytest.raises(ValueError, match="T_world_base: expected a pose on the ground"):
            add_wall_base(scene, planar_transform(0.0, 0.0, 0.5, 0.0))
    finally:
        scene.close()


def _plate_pixels(renderer: str, eye_distance: float) -> tuple[int, int]:
    """The base's purple pixels (the survey's mask) and the bare ground's (the survey's outline
    is drawn against them) seen from ``eye_distance`` m out, 0.9 m up."""
    import cv2

    from brickfit.strategy.wall_perception import bare_ground, plate_mask

    cam = brickfit.CameraIntrinsics(fx=525.0, fy=525.0, cx=319.5, cy=239.5, width=640, height=480)
    with BrickScene(renderer=renderer) as scene:  # type: ignore[arg-type]
        T_world_base = planar_transform(1.0, -2.0, 0.0, np.pi / 2 + 0.03)
        add_wall_base(scene, T_world_base)
        eye = (T_world_base @ [0.6, -eye_distance, 0.9, 1.0])[:3]
        target = (T_world_base @ [0.3, 0.2, 0.0, 1.0])[:3]
        frame = RgbdCamera(cam, noise=None, renderer=renderer).render(scene, look_at(eye, target))  # type: ignore[arg-type]
        hsv = cv2.cvtColor(np.ascontiguousarray(frame.rgb), cv2.COLOR_RGB2HSV)
        return int(plate_mask(hsv).sum()), int(bare_ground(hsv).sum())


@pytest.mark.parametrize("eye_distance", [1.5, 3.0])
def test_the_egl_renderer_draws_the_base_whole(eye_distance):
    """The EGL renderer z-fought the 3 mm base with the ground's box (16-25 % of its pixels lost
    from 1-3 m, in stripes); with the ground not drawn under it (BrickScene.cut_ground) it
    draws the base as the software renderer does, within 2 % of its pixels, and the ground
    around it within 2 % too."""
    (egl, egl_ground), (tiny, tiny_ground) = _plate_pixels("egl", eye_distance), _plate_pixels("tiny", eye_distance)
    assert tiny > 5000 and tiny_ground > 50000
    assert abs(egl - tiny) < 0.02 * tiny, (egl, tiny)
    assert abs(egl_ground - tiny_ground) < 0.02 * tiny_ground, (egl_ground, tiny_ground)


def test_the_ground_cut_for_the_base_still_holds_bricks_and_refuses_bad_holes():
    """The ground drawn around the base's L (add_wall_base): pieces whose tops lie at z = 0, none
    over the base, covering the 50 m square less the base; a brick dropped in a hole rests on
    the ground's collision box; bad holes and a second frame are refused."""
    import pybullet

    from brickfit.sim.scene import GROUND_HALF

    with BrickScene(renderer="tiny") as scene:
        T_world_base = planar_transform(1.0, -2.0, 0.0, 0.4)
        add_wall_base(scene, T_world_base)
        T_base_world = np.linalg.inv(T_world_base)
        pieces = pybullet.getVisualShapeData(scene.ground, physicsClientId=scene.client)
        area = 0.0
        for piece in pieces:
            size, centre = np.array(piece[3]), np.array(piece[5]) + [0.0, 0.0, -GROUND_HALF[2]]
            assert centre[2] + size[2] / 2 == pytest.approx(0.0, abs=1e-9)  # its top on the ground
            c = T_base_world @ np.append(centre, 1.0)
            assert not (0 < c[0] < SEGMENT_LENGTH and 0 < c[1] < SEGMENT_WIDTH)  # not over the rgb segment
            assert not (0 < c[0] < SEGMENT_WIDTH and SEGMENT_WIDTH < c[1] < SEGMENT_WIDTH + SEGMENT_LENGTH)
            area += size[0] * size[1]
        assert area == pytest.approx((2 * GROUND_HALF[0]) ** 2 - 2 * SEGMENT_LENGTH * SEGMENT_WIDTH, rel=1e-9)
    red = brickfit.Brick.mbzirc("red")
    with BrickScene(renderer="tiny") as scene:
        T = planar_transform(1.0, 0.5, 0.0, 0.3)
        scene.cut_ground(T, [(0.0, 1.0, 0.0, 1.0)])
        # dropped where the ground is not drawn, a brick comes to rest on the ground's box
        body = scene.add_brick(red, T @ planar_transform(0.5, 0.5, red.height / 2 + 0.05, 0.0))

        for _ in range(480):
            pybullet.stepSimulation(physicsClientId=scene.client)
        assert scene.T_world_brick(body)[2, 3] == pytest.approx(red.height / 2, abs=2e-3)
        scene.cut_ground(T, [(2.0, 3.0, 0.0, 1.0)])  # more holes in the same frame
        assert len(scene.ground_holes) == 2
        with pytest.raises(ValueError, match="holes: expected holes the ground can be drawn around in at most 16"):
            scene.cut_ground(T, [(k + 0.0, k + 0.5, k + 0.0, k + 0.5) for k in range(4, 12)])
        assert len(scene.ground_holes) == 2  # refused, the ground as it was
        with pytest.raises(ValueError, match=r"holes\[0\]: expected \(x_min, x_max, y_min, y_max\)"):
            scene.cut_ground(T, [(1.0, 0.0, 0.0, 1.0)])
        with pytest.raises(ValueError, match="T_world_frame: expected the frame of the holes cut before"):
            scene.cut_ground(planar_transform(0.0, 0.0, 0.0, 0.0), [(0.0, 1.0, 0.0, 1.0)])
        with pytest.raises(ValueError, match="T_world_frame: expected a pose on the ground"):
            scene.cut_ground(planar_transform(0.0, 0.0, 0.2, 0.0), [(0.0, 1.0, 0.0, 1.0)])
