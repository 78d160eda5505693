"""The wall build (docs/wall.md): the net's structure, the base's perception against the
truth of rendered views, the build's settings. (A whole build is measured by `brickfit wall`,
not here: one takes minutes.)"""

from __future__ import annotations

import numpy as np
import pytest

from brickfit.geometry import planar_transform
from brickfit.sim.wall import WallPattern
from brickfit.strategy.interface import CameraFrame
from brickfit.strategy.nets import _t
from brickfit.strategy.petri import PetriNet
from brickfit.strategy.wall_net import CARRYING_STAGES, DRIVING_STAGES, wall_net
from brickfit.strategy.wall_perception import WallEstimator
from brickfit.strategy.wall_policy import carry_wrist
from brickfit.trials.scenario import scaled_intrinsics
from brickfit.wallbuild.loop import BuildConfig
from brickfit.wallbuild.survey_check import sight_from_approach, survey_from_standoff


def test_the_wall_net_reaches_no_forbidden_marking():
    net = wall_net(3, retries=2)
    assert net.violations() == []
    forbidden = [dict(f) for f in net.forbidden]
    for s in DRIVING_STAGES:  # never drives with the arm out
        assert {s: 1, "arm_out": 1} in forbidden
    for s in ("lower", "release"):  # never lowers or lets go away from the wall
        assert {s: 1, "away_from_wall": 1} in forbidden
    for s in CARRYING_STAGES:
        assert {s: 1, "magnet_off": 1} in forbidden


def test_the_structural_check_catches_a_net_that_releases_away_from_the_wall():
    net = wall_net(2, retries=1)
    # the same net with the wall's places cut out of the placing: the release becomes reachable away from it
    cut = {"arrived": ({"align": 1}, {"survey": 1}), "set_down": ({"lower": 1, "magnet_on": 1},
                                                                 {"release": 1, "magnet_off": 1}),
           "inspected": ({"inspect": 1, "laying": 1}, {"select": 1, "placed": 1})}
    broken = [_t(t.name, *cut[t.name], {}, {}) if t.name in cut else t for t in net.transitions]
    bad = PetriNet("broken", net.initial, broken, forbidden=list(net.forbidden))
    assert any(m.get("release") and m.get("away_from_wall") for m in bad.violations())


def test_the_net_builds_every_brick_in_order_and_only_then_completes():
    net = wall_net(2, retries=1)
    cycle = ["next_brick", "found", "in_reach", "above_plate", "at_grasp_pose", "attached", "lifted", "stowed_arm",
             "near_wall", "sighted", "arrived", "surveyed", "over_slot", "set_down", "let_go", "withdrawn", "inspected"]
    for name in cycle:
        net.fire(name)
    with pytest.raises(RuntimeError):
        net.fire("complete")  # one of two laid
    for name in cycle:
        net.fire(name)
    net.fire("complete")
    assert net.marked().get("built") == 1 and net.marked().get("placed") == 2


def test_a_brick_laid_off_its_slot_is_gripped_again_and_placed_again_once_per_retry():
    net = wall_net(1, retries=1)
    cycle = ["next_brick", "found", "in_reach", "above_plate", "at_grasp_pose", "attached", "lifted", "stowed_arm",
             "near_wall", "sighted", "arrived", "surveyed", "over_slot", "set_down", "let_go", "withdrawn"]
    for name in cycle:
        net.fire(name)
    net.fire("adjust")
    assert net.marked().get("regrasp") == 1 and net.marked().get("arm_out") == 1
    assert net.marked().get("magnet_off") == 1 and net.marked().get("retries_used") == 1
    for name in ["regripped", "reattached", "over_slot", "set_down", "let_go", "withdrawn"]:
        net.fire(name)
    with pytest.raises(RuntimeError):
        net.fire("adjust")  # no retry left: the placement stands
    net.fire("inspected")
    net.fire("complete")
    assert net.marked().get("built") == 1
    # a missed regrip: the magnet off, the arm back, the brick looked at again
    net = wall_net(1, retries=1)
    for name in cycle + ["adjust", "regripped", "regrip_missed", "withdrawn"]:
        net.fire(name)
    assert net.marked().get("inspect") == 1 and net.marked().get("magnet_off") == 1


def test_a_blocked_lowering_lifts_the_brick_and_looks_again_once_per_retry():
    net = wall_net(1, retries=1)
    for name in ["next_brick", "found", "in_reach", "above_plate", "at_grasp_pose", "attached", "lifted",
                 "stowed_arm", "near_wall", "sighted", "arrived", "surveyed", "over_slot"]:
        net.fire(name)
    net.fire("blocked")
    assert net.marked().get("rise") == 1 and net.marked().get("magnet_on") == 1
    assert net.marked().get("arm_out") == 1 and net.marked().get("retries_used") == 1
    net.fire("risen")
    assert net.marked().get("survey") == 1 and net.marked().get("stowed") == 1 and net.marked().get("at_wall") == 1
    for name in ["surveyed", "over_slot"]:
        net.fire(name)
    with pytest.raises(RuntimeError):
        net.fire("blocked")  # no retry left: the lowering goes on
    for name in ["set_down", "let_go", "withdrawn", "inspected", "complete"]:
        net.fire(name)
    assert net.marked().get("built") == 1


def test_a_dropped_brick_leads_to_a_new_pick_not_a_stuck_robot():
    net = wall_net(1, retries=1)
    for name in ["next_brick", "found", "in_reach", "above_plate", "at_grasp_pose", "attached", "lifted",
                 "stowed_arm"]:
        net.fire(name)
    net.fire("dropped_transport")
    net.fire("recovered_away")
    assert net.marked().get("search") == 1 and net.marked().get("magnet_off") == 1
    assert net.marked().get("retries_used") == 1 and not net.marked().get("retries_left")
    # no retry left: the next drop can only give up
    for name in ["found", "in_reach", "above_plate", "at_grasp_pose", "attached", "lifted", "stowed_arm"]:
        net.fire(name)
    with pytest.raises(RuntimeError):
        net.fire("dropped_transport")
    net.fire("give_up_transport")
    assert net.marked().get("failed") == 1


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_the_base_is_seen_within_a_centimetre(seed):
    """From the placing stand-off, the corner end and then a slot in view, the prior off by up
    to 10 cm and 3 degrees (brickfit.wallbuild.survey_check): the wall frame within 6 mm
    along and across and 0.25 degrees of the truth (bench/results/wall_perception.json: max
    2.2 mm, 1.8 mm, 0.07 degrees over 10 seeds; with the plate pixels' centres as its outline,
    before the sub-pixel outline, 5.9 mm, 7.4 mm and 0.20 degrees)."""
    r = survey_from_standoff(seed)
    assert all(n > 0 for n in r["pixels"])
    assert r["fitted"] and r["end_seen"]
    assert abs(r["along_m"]) < 0.006 and abs(r["across_m"]) < 0.006
    assert abs(np.degrees(r["yaw_rad"])) < 0.25


@pytest.mark.parametrize("seed", [0, 1])
def test_the_far_edge_gives_the_base_across_and_its_yaw(seed):
    """The survey with a blue brick held (it hides the near edge): the far edge, mirrored, gives
    the offset across and the yaw within the near edge's tolerances; the position along is left
    as it was (no end looked for)."""
    r = survey_from_standoff(seed, edge="far")
    assert all(n > 0 for n in r["pixels"])
    assert r["fitted"]
    # along: the prior's, up to the turn of the correction (its offset across, at most 0.1 m,
    # times the yaw corrected, at most 0.05 rad)
    assert abs(r["along_m"] - r["prior_along_m"]) < 0.006
    assert abs(r["across_m"]) < 0.015
    assert abs(np.degrees(r["yaw_rad"])) < 0.5


@pytest.mark.parametrize("seed", [1, 3, 4])
def test_the_sight_from_the_approach_point_finds_the_base(seed):
    """The sight (WallPolicy, at the approach point 1.6 m out; the estimate off as a trip's
    odometry leaves it, up to 0.4 m along, 0.2 m across and 8 degrees at the slot; the robot
    where the estimate put it), looking 0.5 m into the segment from its nearer end: the end
    seen and the estimate at the slot within 1 cm along and across and 0.3 degrees (by hand,
    seeds 0-15: all fitted with the end, within 3 mm along, 4.4 mm across, 0.15 degrees; seeds
    1, 3 and 4 have slots 0.65-0.85 m from an end, where a look at the end itself saw too
    short a stretch of the edge). With the slot's stretch in view and no end (a blue brick's
    sight): across and yaw as well, the position along kept within 2 cm."""
    r = sight_from_approach(seed, end=True)
    assert all(n > 0 for n in r["pixels"])
    assert r["fitted"] and r["end_seen"]
    assert abs(r["prior_along_m"]) > 0.15  # there was something to correct
    assert abs(r["along_m"]) < 0.01 and abs(r["across_m"]) < 0.01
    assert abs(np.degrees(r["yaw_rad"])) < 0.3
    r = sight_from_approach(seed)
    assert r["fitted"] and not r["end_seen"]
    assert abs(r["across_m"]) < 0.01 and abs(np.degrees(r["yaw_rad"])) < 0.3
    assert abs(r["along_m"] - r["prior_along_m"]) < 0.02


def test_fit_names_a_bad_edge():
    est = WallEstimator(scaled_intrinsics(640, 480), np.eye(4))
    with pytest.raises(ValueError, match="edge"):
        est.fit(edge="middle")


def test_an_empty_view_fits_nothing_and_keeps_the_prior():
    intr = scaled_intrinsics(640, 480)
    prior = planar_transform(1.0, 2.0, 0.0, 0.3)
    est = WallEstimator(intr, prior)
    est.start_survey()
    rgb = np.full((480, 640, 3), 110, np.uint8)
    assert est.observe(CameraFrame(rgb, np.zeros((480, 640), np.float32), np.eye(4), 0.0)) == 0
    assert not est.fit(end=0.0)
    np.testing.assert_array_equal(est.T_odom_wall, prior)


def test_build_settings_name_what_is_wrong():
    with pytest.raises(ValueError, match="layers"):
        BuildConfig(layers=0)
    with pytest.raises(ValueError, match="pattern.orange"):
        BuildConfig(pattern=WallPattern((("red",),), (1,)))
    with pytest.raises(ValueError, match="n_bricks"):
        wall_net(0)


def test_the_summary_counts_complete_builds_and_every_released_brick():
    from brickfit.wallbuild.runner import summarise

    placed = {"placed": True, "within_tolerance": True, "position_error_m": 0.01, "yaw_error_rad": 0.01, "time_s": 30.0}
    off = {"placed": False, "within_tolerance": False, "position_error_m": 0.4, "yaw_error_rad": 0.2, "time_s": 20.0}
    records = [{"seed": 0, "complete": True, "bricks_requested": 1, "bricks": [placed]},
               {"seed": 1, "complete": False, "bricks_requested": 2, "bricks": [off, {"placed": False}],
                "failures": [{"stage": "failed", "reason": "trial time out in search"}]}]
    s = summarise(records)
    assert s["builds"] == 2 and s["builds_complete"] == 1 and s["success_rate"] == 0.5
    assert s["bricks_requested"] == 3 and s["bricks_placed"] == 1 and s["bricks_released"] == 2
    assert s["max_placement_error_m"] == 0.01 and s["max_released_error_m"] == 0.4
    assert s["failures"] == [{"seed": 1, "stage": "failed", "reason": "trial time out in search"}]


def test_the_cli_names_a_bad_pattern_file(tmp_path, capsys):
    from brickfit.cli import main

    bad = tmp_path / "p.json"
    bad.write_text('{"layers": [["red", "purple"]], "orange": [0]}')
    with pytest.raises(SystemExit):
        main(["wall", "--pattern", str(bad), "--out", str(tmp_path / "out")])
    assert "layers[0][1]" in capsys.readouterr().err


@pytest.mark.parametrize("sight", [False, True])
def test_a_short_build_places_two_red_bricks_within_tolerance(sight):
    """The issue's short build: two red bricks from their pile (the arena's 5 m; seed 0,
    640x480, about a minute): the build completes with both within 3 cm and 2 degrees of their
    slots, as built by default and with the sight from the approach point (off by default).
    Piles closer to the wall fail this seed (at 2.5 m the transport, at 3.5 m the hover over
    the second slot time out; docs/wall.md), so the test keeps the arena's distance."""
    from brickfit.wallbuild.loop import run_build

    record = run_build(BuildConfig(seed=0, pattern=WallPattern((("red", "red"),), (0,)), time_per_brick=60.0,
                                   sight=sight))
    assert record["sight"] is sight
    assert record["complete"], (record["final_stage"], record["reason"])
    if sight:  # each brick's sight was taken, with the segment's end seen
        assert all(p["survey"]["sight"]["taken"] and p["survey"]["sight"]["end_seen"] is not None
                   for p in record["placements_measured"]), record["placements_measured"]
    assert record["bricks_placed"] == 2 and record["bricks_within_tolerance"] == 2
    for b in record["bricks"]:
        assert b["position_error_m"] < 0.03 and abs(b["yaw_error_rad"]) < np.radians(2.0), b


def test_a_laid_neighbours_facing_end_gives_the_shift_along():
    """neighbour_shift on synthetic points of a red brick laid 4 cm further along than its slot
    (its top and its end faces, 2 mm noise): the facing end's shift within 5 mm, from either
    side; too few points, or none on its footprint, give None."""
    from brickfit.strategy.wall_perception import neighbour_shift

    rng = np.random.default_rng(0)
    T_odom_wall = planar_transform(1.0, -2.0, 0.0, 0.4)
    T_wall_slot = planar_transform(1.2, 0.2, 0.303, 0.0)  # the second layer: heights from the slot's
    length, true_shift = 0.3, 0.04
    x = rng.uniform(-length / 2, length / 2, 3000) + 1.2 + true_shift
    top = np.column_stack([x, rng.uniform(0.1, 0.3, 3000), np.full(3000, 0.403)])
    ends = np.array([[1.2 + true_shift + sx * length / 2, y, z] for sx in (-1, 1)
                     for y in np.linspace(0.1, 0.3, 20) for z in np.linspace(0.21, 0.4, 20)])
    # a brick of the layer below, longer, under it: not the neighbour's
    below = np.column_stack([rng.uniform(0.8, 1.8, 3000), rng.uniform(0.1, 0.3, 3000), np.full(3000, 0.203)])
    pts_wall = np.vstack([top, ends, below]) + rng.normal(0.0, 0.002, (6000 + len(ends), 3))
    pts_odom = pts_wall @ T_odom_wall[:3, :3].T + T_odom_wall[:3, 3]
    for side in (1, -1):
        shift = neighbour_shift(pts_odom, T_odom_wall, T_wall_slot, length, side)
        assert shift is not None and abs(shift - true_shift) < 0.005, (side, shift)
    assert neighbour_shift(pts_odom[:20], T_odom_wall, T_wall_slot, length, 1) is None
    far = T_odom_wall @ planar_transform(3.0, 0.2, 0.0, 0.0)
    assert neighbour_shift(pts_odom, T_odom_wall, np.linalg.inv(T_odom_wall) @ far, length, 1) is None
    # the map 40 cm off along (the odometry's drift over a trip): found only with the reach
    off = T_wall_slot @ planar_transform(-0.4, 0.0, 0.0, 0.0)
    shift = neighbour_shift(pts_odom, T_odom_wall, off, length, 1, reach=0.5)
    assert shift is not None and abs(shift - (0.4 + true_shift)) < 0.005, shift
    assert neighbour_shift(pts_odom, T_odom_wall, off, length, 1) is None  # cut by the window


def test_the_held_brick_is_left_out_of_the_neighbours_points():
    """neighbour_points on a synthetic frame (a flat scene 1.5 m ahead): a large red patch at
    the bottom of the image (the held red brick, nearer) and a smaller one above it (the laid
    red neighbour). Without ``hide`` the largest component, the held brick's, is taken; with
    the held brick's outline (held_outline, its box 0.5 m ahead at the bottom of the view)
    left out, the neighbour's. A box behind the camera has no outline."""
    import brickfit
    from brickfit.strategy.wall_perception import held_outline, neighbour_points

    camera = scaled_intrinsics(640, 480)
    rgb = np.full((480, 640, 3), 140, np.uint8)
    rgb[300:480, 100:560] = (200, 20, 20)  # the held brick
    rgb[120:200, 250:390] = (200, 20, 20)  # the neighbour
    depth = np.full((480, 640), 1.5, np.float32)
    frame = CameraFrame(rgb, depth, np.eye(4), 0.0)
    red = brickfit.Brick.mbzirc("red")

    def pixels(points):  # the points' pixel rows (camera frame = odometry frame here)
        return camera.fy * points[:, 1] / points[:, 2] + camera.cy

    v = pixels(neighbour_points(frame, camera, red))
    assert len(v) > 0 and v.min() > 290  # the held brick's patch
    # the held brick's box, 0.45 m ahead, low in the view: its outline covers the bottom patch
    T_camera_held = planar_transform(0.0, 0.0, 0.0, 0.0)
    T_camera_held[:3, 3] = [0.0, 0.17, 0.45]
    hide = held_outline(T_camera_held, (0.6, 0.2, 0.2), camera)
    assert hide is not None and hide[:, 1].max() > 480 and 210 < hide[:, 1].min() < 300, hide
    v = pixels(neighbour_points(frame, camera, red, hide))
    assert len(v) > 0 and v.min() > 110 and v.max() < 210  # the neighbour's patch only
    T_camera_held[:3, 3] = [0.0, 0.0, -0.5]
    assert held_outline(T_camera_held, (0.6, 0.2, 0.2), camera) is None


def test_the_segments_end_a_metre_off_is_found_only_in_the_widened_window():
    """end_position on synthetic outline points: the corner end's short edge (y 0.05-0.35 m)
    1 m further along than the estimate has it (the odometry's drift after a long trip), and
    the near edge beyond it (y = 0, outside the band the end is read from): not found within
    the default window, found within 2 mm when the
    window is widened as a survey that missed the end widens it."""
    from brickfit.strategy.wall_perception import END_WINDOW, end_position

    rng = np.random.default_rng(1)
    true_end = 1.0
    short = np.column_stack([np.full(200, true_end), rng.uniform(0.0, 0.4, 200)])
    near = np.column_stack([rng.uniform(true_end, true_end + 1.5, 300), np.zeros(300)])
    r = np.vstack([short, near]) + rng.normal(0.0, 0.001, (500, 2))
    assert end_position(r, 0.0) is None
    found = end_position(r, 0.0, END_WINDOW + 2 * 0.6)
    assert found is not None and abs(found - true_end) < 0.002, found


def test_a_survey_that_missed_the_end_looks_further_along_each_time():
    """The end's looks: there and end_scan either side at first; one end_scan further either
    side after each survey at the stand-off that missed it, at most END_WIDEN further."""
    from types import SimpleNamespace

    from brickfit.strategy.wall_policy import END_WIDEN, WallConfig, WallPolicy

    w = WallConfig()
    for looks, widest in ((0, 1), (1, 2), (2, 3), (5, 1 + END_WIDEN)):
        p = SimpleNamespace(wall=w, looks_here=looks, sight_fit={"taken": True, "end_seen": None})
        p._end_widening = lambda p=p: WallPolicy._end_widening(p)  # type: ignore[misc]
        p.sight_saw_end = lambda p=p: WallPolicy.sight_saw_end(p)  # type: ignore[misc]
        offsets = WallPolicy._end_offsets(p)  # type: ignore[arg-type]
        assert offsets[0] == 0.0 and len(offsets) == 1 + 2 * widest, (looks, offsets)
        assert max(offsets) == pytest.approx(widest * w.end_scan) and min(offsets) == pytest.approx(-widest * w.end_scan)
        # after a sight that saw the end, the first survey looks only there; a later one as before
        p.sight_fit = {"taken": True, "end_seen": 0.01}
        assert WallPolicy._end_offsets(p) == ([0.0] if looks == 0 else offsets)  # type: ignore[arg-type]
        p.sight_fit = {"taken": False, "end_seen": 0.01}  # a sight not taken counts for nothing
        assert WallPolicy._end_offsets(p) == offsets  # type: ignore[arg-type]


def _survey_policy(looks: int, colours: tuple[str, ...]):
    """A stand-in for WallPolicy's survey planning: job 1 of ``colours`` laid along the rgb
    segment (the slots of brickfit.sim.wall), job 0 laid and measured 5 mm off."""
    from types import SimpleNamespace

    from brickfit.sim.wall import slots
    from brickfit.strategy.wall_policy import BrickJob, Placement, WallConfig, WallPolicy

    jobs = [BrickJob(s.colour, s.T_base_brick) for s in slots(WallPattern((colours,), (0,)))]
    p = SimpleNamespace(wall=WallConfig(), looks_here=looks, job=1, jobs=jobs, sight_fit=None,
                        placements=[Placement(0, colours[0], {}, measured_error_m=0.005)],
                        wall_view=SimpleNamespace(T_odom_wall=planar_transform(-2.0, 1.0, 0.0, np.pi / 2)),
                        long_brick=colours[1] == "blue")
    for name in ("_slot_and_end", "_end_wanted", "_end_widening", "_end_extra", "_end_offsets", "_neighbour",
                 "_survey_neighbour", "_edge", "_edge_y", "sight_saw_end"):
        setattr(p, name, (lambda f: lambda *a: f(p, *a))(getattr(WallPolicy, name)))
    return p


def test_a_survey_that_missed_the_end_also_looks_at_the_laid_neighbour():
    """A slot within end_view of the segment's far end (x = 4 m): the first survey looks only
    for that end; one after a
    survey that missed it also looks at the laid neighbour's facing end (its larger x, mid-
    height: the neighbour's points then give the position along if the end is missed again);
    a blue brick's survey (the end never looked for) at the slot and the neighbour's end."""
    from brickfit.strategy.wall_policy import WallPolicy

    first, again = _survey_policy(0, ("red", "green")), _survey_policy(1, ("red", "green"))
    assert WallPolicy._survey_neighbour(first) is None  # type: ignore[arg-type]
    assert WallPolicy._survey_neighbour(again)[0] is again.jobs[0]  # type: ignore[arg-type,index]
    T_wall_odom = np.linalg.inv(again.wall_view.T_odom_wall)

    def in_wall(p):
        return np.array([(T_wall_odom @ np.append(t, 1.0))[:3] for t in WallPolicy._look_targets(p)])

    looks, widened = in_wall(first), in_wall(again)
    assert np.allclose(looks[:, 1:], 0.0, atol=1e-9) and np.all(np.abs(looks[:, 0] - 4.0) <= 0.6 + 1e-9)  # the end's only
    assert np.allclose(widened[:-1, 1:], 0.0, atol=1e-9) and len(widened) - 1 > len(looks)  # the end's, further ...
    facing = widened[-1]  # ... and the neighbour's
    red = again.jobs[0].T_wall_slot
    assert facing == pytest.approx([red[0, 3] + 0.15, red[1, 3], red[2, 3]], abs=1e-9)
    blue = _survey_policy(0, ("red", "blue"))
    assert WallPolicy._end_wanted(blue) is None  # type: ignore[arg-type]
    assert len(WallPolicy._look_targets(blue)) == 2  # type: ignore[arg-type]


def test_a_base_is_off_the_approach_line_only_along_the_wall():
    """off_approach_line (read when the survey sends the base to realign): the base's offset
    from the slot along the wall (the wall frame's x), whatever its distance across, against
    realign_lateral (0.6 m)."""
    from types import SimpleNamespace

    from brickfit.strategy.wall_policy import WallConfig, WallPolicy

    T_odom_wall = planar_transform(-2.0, 1.0, 0.0, np.pi / 2 + 0.1)
    T_odom_slot = T_odom_wall @ planar_transform(1.5, 0.2, 0.1, 0.0)
    p = SimpleNamespace(wall=WallConfig(), wall_view=SimpleNamespace(T_odom_wall=T_odom_wall),
                        T_odom_slot=lambda: T_odom_slot)
    for along, across, off in ((0.0, -0.75, False), (0.5, -0.75, False), (-0.7, -0.75, True), (1.0, -0.2, True)):
        base = T_odom_wall @ planar_transform(1.5 + along, 0.2 + across, 0.0, 0.0)
        s = SimpleNamespace(T_odom_base=base)
        assert WallPolicy.off_approach_line(p, s) is off, (along, across)  # type: ignore[arg-type]


@pytest.mark.parametrize("q6", [-2.9, -1.0, 0.4, 2.8])
def test_the_wrist_turn_reaches_its_yaw_with_the_last_joint_in_range(q6):
    """WallPolicy._wrist_turn on the arm's model (a carry-like posture, the last joint at q6):
    with a blue brick the joint angle it predicts stays 1 rad (wrist_margin) inside its +-3.1
    rad range, and there the tool's yaw is the target's (the sign of the joint's effect on
    the yaw is right); with a red brick it is the shorter turn of the two."""
    from types import SimpleNamespace

    import brickfit
    from brickfit.geometry import wrap_angle
    from brickfit.sim.kinematics import ArmKinematics
    from brickfit.strategy.wall_policy import WallConfig, WallPolicy

    kin = ArmKinematics()
    try:
        fake = SimpleNamespace(wall=WallConfig(), brick=brickfit.Brick.mbzirc("blue"), long_brick=True,
                               robot_kinematics=lambda: kin)
        fake._tool_yaw = lambda T, q: WallPolicy._tool_yaw(fake, T, q)  # type: ignore[attr-defined]
        T = planar_transform(1.0, 2.0, 0.0, 0.7)
        q = np.array([0.0, 1.47, -1.15, 0.0, -1.89, q6])
        yaw_now = fake._tool_yaw(T, q)
        for d in (0.5, -0.5, 1.4):
            targets = [yaw_now + d, yaw_now + d + np.pi]
            k, turn, q6_end = WallPolicy._wrist_turn(fake, T, q, targets)
            assert abs(q6_end) <= 3.1 - fake.wall.wrist_margin + 1e-9, (d, k, turn, q6_end)
            q_end = q.copy()
            q_end[5] = q6_end
            assert abs(wrap_angle(fake._tool_yaw(T, q_end) - targets[k])) < 0.02, (d, k, q6_end)
        fake.brick, fake.long_brick = brickfit.Brick.mbzirc("red"), False
        k, turn, _ = WallPolicy._wrist_turn(fake, T, q, [yaw_now + 0.5, yaw_now + 0.5 + np.pi])
        assert k == 0 and abs(turn - 0.5) < 1e-9
    finally:
        kin.close()


def test_the_outline_lies_between_plate_and_ground_pixels_and_ignores_the_arm():
    """A plate of columns 3-6 (rows 2-5) on bare ground: its outline's points lie half a pixel
    outside its pixels' centres, on all four sides; beside a bluish grey like the arm's (not
    the floor's warm grey) there is none."""
    import cv2

    from brickfit.sim.scene import GROUND_RGBA
    from brickfit.sim.wall import BASE_RGBA
    from brickfit.strategy.wall_perception import bare_ground, outline, plate_mask

    rgb = np.zeros((10, 12, 3), np.uint8)
    rgb[:] = (np.array(GROUND_RGBA[:3]) * 255).astype(np.uint8)
    rgb[2:6, 3:7] = (np.array(BASE_RGBA[:3]) * 255).astype(np.uint8)
    rgb[:, 9:] = (np.array([0.35, 0.35, 0.40]) * 255).astype(np.uint8)  # the arm's links (atrv_arm.urdf)
    hsv = cv2.cvtColor(rgb, cv2.COLOR_RGB2HSV)
    plate, ground = plate_mask(hsv, min_pixels=1), bare_ground(hsv)
    assert plate.sum() == 16 and not ground[:, 9:].any() and ground[0, 0]
    u, v = outline(plate, ground)
    assert len(u) == 16  # 4 sides of 4 pixels
    assert set(np.round(u[(v >= 2) & (v <= 5)], 1)) >= {2.5, 6.5}
    assert set(np.round(v[(u >= 3) & (u <= 6)], 1)) >= {1.5, 5.5}
    rgb[2:6, 7:9] = rgb[0, 9]  # the arm beside the plate's right side: no outline there
    u2, v2 = outline(plate, bare_ground(cv2.cvtColor(rgb, cv2.COLOR_RGB2HSV)))
    assert len(u2) == 12 and not np.any(np.isclose(u2, 6.5))


def test_a_laid_brick_pushed_off_its_slot_is_placed_again(monkeypatch):
    """One red brick (seed 0, 640x480): the simulator pushes it 6 cm along its slot and turns
    it 10 degrees just after its release; the inspection sees it off, the strategy grips it
    again and places it again: within 3 cm and 2 degrees of its slot in the end."""
    import pybullet

    from brickfit.sim import robot as robot_module
    from brickfit.wallbuild.loop import run_build

    robots = []
    update = robot_module.Robot.update_magnet

    def capture(self):
        if not robots:
            robots.append(self)
        return update(self)

    monkeypatch.setattr(robot_module.Robot, "update_magnet", capture)
    state = {"held": None, "pushed": False}

    def push(policy):
        if not robots:
            return
        robot = robots[0]
        if robot.held is not None:
            state["held"] = robot.held
        if policy.stage() == "withdraw" and not state["pushed"] and state["held"] is not None:
            pos, orn = pybullet.getBasePositionAndOrientation(state["held"], physicsClientId=robot.client)
            R = np.array(pybullet.getMatrixFromQuaternion(orn)).reshape(3, 3)
            yaw = np.arctan2(R[1, 0], R[0, 0]) + np.radians(10.0)
            moved = np.array(pos) + 0.06 * R[:, 0]
            pybullet.resetBasePositionAndOrientation(state["held"], moved.tolist(),
                                                     pybullet.getQuaternionFromEuler([0.0, 0.0, yaw]),
                                                     physicsClientId=robot.client)
            state["pushed"] = True

    record = run_build(BuildConfig(seed=0, pattern=WallPattern((("red",),), (0,)), time_per_brick=60.0),
                       observer=push)
    assert state["pushed"]
    fired = [f["transition"] for f in record["firings"]]
    assert "adjust" in fired and "reattached" in fired, fired
    assert record["complete"], (record["final_stage"], record["reason"])
    b = record["bricks"][0]
    assert b["position_error_m"] < 0.03 and abs(b["yaw_error_rad"]) < np.radians(2.0), b
    assert record["placements_measured"][0]["adjusted"] and record["placements_measured"][0]["measured_error_m"] > 0.04


def test_a_brick_lowered_onto_its_laid_neighbour_is_lifted_and_placed_after_a_new_look():
    """Two red bricks (seed 0, 640x480): over the second slot the strategy's wall estimate is
    moved 0.15 m along towards the first brick (the odometry's error along, which the surveys
    of a blue brick could not see): the second brick comes down on the first, its lowering is
    blocked (``blocked``), it is lifted back up, the base is looked at again and the brick
    placed within 3 cm and 2 degrees of its slot; the first brick stays within them too."""
    from brickfit.geometry import planar_transform
    from brickfit.wallbuild.loop import run_build

    state = {"moved": False}

    def mislead(policy):
        if policy.job == 1 and policy.stage() == "place_hover" and not state["moved"]:
            policy.wall_view.T_odom_wall = policy.wall_view.T_odom_wall @ planar_transform(-0.15, 0.0, 0.0, 0.0)
            state["moved"] = True

    record = run_build(BuildConfig(seed=0, pattern=WallPattern((("red", "red"),), (0,)), time_per_brick=60.0),
                       observer=mislead)
    assert state["moved"]
    fired = [f["transition"] for f in record["firings"]]
    assert "blocked" in fired and "risen" in fired, fired
    assert record["complete"], (record["final_stage"], record["reason"])
    for b in record["bricks"]:
        assert b["position_error_m"] < 0.03 and abs(b["yaw_error_rad"]) < np.radians(2.0), b


def test_the_carry_wrist_takes_the_half_turn_nearest_the_wrist_even_just_past_its_limit():
    """Build seed 3 of the full layer: the wrist at its limit (3.1 rad) after a survey, the
    carry's angle -3.1 (the same brick as 3.18, 0.08 past the limit): the old choice, within
    the limit only, turned it 3.06 rad to 0.04 and swept the held brick into the arm. Now the
    half turn past the limit is taken to it, and the wrist stays."""
    assert carry_wrist(-3.1, 3.1, 3.1, 0.2) == pytest.approx(3.1)
    assert carry_wrist(0.04, 3.1, 3.1, 0.2) == pytest.approx(3.1)    # 0.04 + pi, to the limit
    assert carry_wrist(0.04, 3.1, 3.1, 0.0) == pytest.approx(0.04)   # no slack: the long way, as before
    assert carry_wrist(0.5, 0.3, 3.1, 0.2) == pytest.approx(0.5)     # near already: unchanged
    assert carry_wrist(0.5, -2.5, 3.1, 0.2) == pytest.approx(0.5 - np.pi)
    assert abs(carry_wrist(1.0, 2.9, 3.1, 0.2)) <= 3.1               # never past the limit


def test_the_sight_turns_the_base_to_face_the_slot_before_it_looks():
    """WallPolicy._sight_turn: a base that came in facing away from its slot turns on the spot
    (drive_to with turn_only 0: no speed) before the sight's look; once within sight_facing it
    says so and the look's clock starts (a look posture 2.2 rad round on the first joint swung a
    held red into the chassis and tore it off: build seed 3, commit 4e1edfb)."""
    from types import SimpleNamespace

    from brickfit.strategy.wall_policy import WallConfig, WallPolicy

    calls = []
    control = SimpleNamespace(set_arm=lambda q: calls.append(("arm", q)),
                              drive_to=lambda s, xy, standoff, speed, turn_only: calls.append(("drive", turn_only)) or 0.0)
    p = SimpleNamespace(wall=WallConfig(), sight_done=False, sight_facing_done=False, control=control, carry_q="carry",
                        now=12.0, look_since=3.0, T_odom_slot=lambda: planar_transform(2.0, 0.0, 0.0, 0.0))
    p.slot_bearing = lambda: WallPolicy.slot_bearing(p)  # type: ignore[arg-type]
    away = SimpleNamespace(T_odom_base=planar_transform(0.0, 0.0, 0.0, np.pi))  # the slot behind it
    p.sensors = away
    assert WallPolicy._sight_turn(p, away) == 0.0  # type: ignore[arg-type]
    assert ("drive", 0.0) in calls and ("arm", "carry") in calls and not p.sight_facing_done
    facing = SimpleNamespace(T_odom_base=planar_transform(0.0, 0.0, 0.0, 0.2))
    p.sensors = facing
    assert WallPolicy._sight_turn(p, facing) is None  # type: ignore[arg-type]
    assert p.sight_facing_done and p.look_since == 12.0
    p.sight_done, p.sight_facing_done, p.sensors = True, False, away  # no sight wanted: no turn either
    assert WallPolicy._sight_turn(p, away) is None  # type: ignore[arg-type]
