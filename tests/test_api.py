"""The public API: names, value types, configuration objects."""

import ast
import re
from pathlib import Path

import numpy as np
import pytest

import brickfit


def test_public_names_are_exported():
    for name in ("Tracker", "CameraIntrinsics", "Brick", "TrackerConfig", "Estimate", "segment",
                 "generate_model", "icp", "KalmanFilter", "initial_pose", "centre_error"):
        assert name in brickfit.__all__
        assert hasattr(brickfit, name)
    assert brickfit.__version__ == "0.1.0"


@pytest.mark.parametrize("colour, length, mass", [("red", 0.30, 1.0), ("green", 0.60, 1.0),
                                                   ("blue", 1.20, 1.5), ("orange", 1.80, 2.0)])
def test_mbzirc_bricks_have_the_organisers_sizes(colour, length, mass):
    b = brickfit.Brick.mbzirc(colour)
    assert (b.length, b.width, b.height, b.mass) == (length, 0.20, 0.20, mass)
    assert b.name == colour


def test_red_hue_window_wraps_around_zero():
    assert brickfit.Brick.mbzirc("red").hsv.wraps
    assert not brickfit.Brick.mbzirc("green").hsv.wraps


def test_camera_intrinsics_defaults_are_kinect_like():
    cam = brickfit.CameraIntrinsics()
    assert (cam.fx, cam.fy, cam.cx, cam.cy, cam.width, cam.height) == (525.0, 525.0, 319.5, 239.5, 640, 480)


def test_tracker_config_takes_keywords_and_nested_configs():
    cfg = brickfit.TrackerConfig(max_rms=0.02, icp=brickfit.IcpConfig(max_iterations=7))
    assert cfg.max_rms == 0.02
    assert cfg.icp.max_iterations == 7
    assert cfg.mode == "kf"
    tracker = brickfit.Tracker(brickfit.CameraIntrinsics(), brickfit.Brick.mbzirc("red"), mode="init", config=cfg)
    assert tracker.mode == "init"
    assert tracker.config.icp.max_iterations == 7


def test_kalman_defaults_are_the_thesis_values_in_si_units():
    k = brickfit.KalmanConfig()
    assert k.r == pytest.approx([0.01, 0.01, 0.01, np.pi / 18, np.pi / 18, np.pi / 18])
    assert k.p0 == pytest.approx([0.1, 0.1, 0.1, 0, 0, 0, 0.3, 0.1, 0.3, 0, 0, 0])
    # eq. (5) per frame, velocities per second: divided by (1/30 s)^2.
    assert np.array(k.q) * k.reference_interval**2 == pytest.approx([0, 0, 0, .05, .05, .05, 0, 0, 0, .01, .1, .01])
    assert k.outlier_angle == pytest.approx(np.pi / 4)


def test_estimate_exposes_pose_state_and_timings(one_frame, camera, red):
    frame, truth = one_frame
    est = brickfit.Tracker(camera, red).update(frame.rgb, frame.depth, frame.T_world_camera)
    assert est.valid and est.status == "ok"
    assert est.pose.shape == (4, 4) and est.pose.dtype == np.float64
    assert est.state.shape == (12,) and est.covariance.shape == (12, 12)
    assert set(est.times) == {"segmentation", "back_projection", "model", "icp", "refine", "filter", "total"}
    assert est.times["total"] >= est.times["icp"] > 0 and est.times["refine"] > 0
    assert est.refined and est.world_filter and est.outline_points > 50
    assert est.pose_covariance.shape == (6, 6) and est.depth_only_sigma.shape == (6,)
    assert np.all(np.linalg.eigvalsh(est.pose_covariance) > 0)
    np.testing.assert_allclose(est.pose_world, frame.T_world_camera @ est.pose, atol=1e-12)
    assert est.point_count > 100 and est.pixel_count > est.point_count
    x, y, w, h = est.bbox
    assert 0 <= x < 640 and 0 <= y < 480 and w > 20 and h > 20


def _split_top_level(text):
    """Splits "a: int = 1, b: tuple[int, int] = (1, 2)" at its top-level commas."""
    parts, depth, start = [], 0, 0
    for i, ch in enumerate(text):
        depth += ch in "([{"
        depth -= ch in ")]}"
        if ch == "," and depth == 0:
            parts.append(text[start:i])
            start = i + 1
    parts.append(text[start:])
    return [p.strip() for p in parts if p.strip()]


def _runtime_signatures(obj):
    """(argument name, has a default, default text) per argument, for every signature pybind11
    wrote into the docstring (several when overloaded); ``self`` left out."""
    lines = (obj.__doc__ or "").splitlines()
    name = obj.__name__
    out = []
    for line in lines:
        line = line.strip()
        m = re.match(rf"^(?:\d+\. )?{re.escape(name)}\((.*)\) -> .*$", line)
        if not m:
            continue
        args = []
        for part in _split_top_level(m.group(1)):
            arg, _, default = part.partition("=")
            arg_name = arg.split(":")[0].strip()
            if arg_name != "self":
                args.append((arg_name, bool(default), default.strip()))
        out.append(args)
    return out


def _stub_signature(fn):
    a = fn.args
    names = [x.arg for x in a.args if x.arg != "self"]
    defaults = [None] * (len(a.args) - len(a.defaults)) + [ast.unparse(d) for d in a.defaults]
    defaults = defaults[len(a.args) - len(names):]
    out = [(n, d is not None, d) for n, d in zip(names, defaults)]
    kw_defaults = [None if d is None else ast.unparse(d) for d in a.kw_defaults]
    out += [(x.arg, d is not None, d) for x, d in zip(a.kwonlyargs, kw_defaults)]
    if a.vararg:
        out.append(("*" + a.vararg.arg, False, None))
    if a.kwarg:
        out.append(("**" + a.kwarg.arg, False, None))
    return out


def test_the_typed_stub_matches_the_binding():
    """The stub (regenerated by `make stubs`) names what the module has, and every function's
    and method's arguments, in order, with the same defaults."""
    import brickfit._core as core

    stub = ast.parse((Path(brickfit.__file__).parent / "_core.pyi").read_text())
    names = {n.name for n in stub.body if isinstance(n, (ast.ClassDef, ast.FunctionDef))}
    names |= {t.id for n in stub.body if isinstance(n, ast.AnnAssign) for t in [n.target] if not t.id.startswith("__")}
    public = {n for n in dir(core) if not n.startswith("_")}
    assert names == public

    checked = 0
    scopes = [(core, stub.body)] + [(getattr(core, n.name), n.body) for n in stub.body if isinstance(n, ast.ClassDef)]
    for owner, body in scopes:
        for fn in (n for n in body if isinstance(n, ast.FunctionDef)):
            if fn.name.startswith("__") and fn.name != "__init__" or isinstance(getattr(owner, fn.name), property):
                continue
            runtime = _runtime_signatures(getattr(owner, fn.name))
            assert runtime, f"{owner.__name__}.{fn.name}: no signature in its docstring"
            stub_sig = _stub_signature(fn)
            match = [r for r in runtime if [x[:2] for x in r] == [x[:2] for x in stub_sig]]
            assert match, f"{owner.__name__}.{fn.name}: stub {stub_sig} vs binding {runtime}"
            for (n, has, d_stub), (_, _, d_run) in zip(stub_sig, match[0]):
                if has and d_stub != "...":
                    assert d_stub == d_run, f"{owner.__name__}.{fn.name}({n}=...): stub {d_stub} vs binding {d_run}"
            checked += 1
    assert checked > 20
    # ... and the other way: every public method of a bound class is in the stub.
    for cls in (n for n in stub.body if isinstance(n, ast.ClassDef)):
        in_stub = {f.name for f in cls.body if isinstance(f, ast.FunctionDef)}
        bound = {k for k, v in vars(getattr(core, cls.name)).items()
                 if not k.startswith("_") and not isinstance(v, property) and callable(getattr(getattr(core, cls.name), k))}
        assert bound <= in_stub, f"{cls.name}: not in the stub: {sorted(bound - in_stub)}"
