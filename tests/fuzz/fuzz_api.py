"""Coverage-guided fuzzing of brickfit's public API with atheris (libFuzzer over CPython).

Each input picks one entry point (the tracker and its methods, the step functions, the
config classes, the Kalman filter, the simulator's constructors) and builds its arguments
from the fuzzer's bytes: arrays of any shape, dtype, memory order and stride, sizes that
disagree with the camera's or with the previous call's, NaN / inf / huge / negative values,
synthetic frames with a brick-coloured patch and plausible depth (so that the deep paths,
ICP and the refinement, run on nonsense geometry), random configs. A rejection must be a
ValueError or TypeError whose message names the argument or config field it is about;
anything else (another exception, a crash, a hang past -timeout) is a finding.

Coverage: atheris instruments the Python bytecode (brickfit's modules and this harness) (the binding's checks are reached
through them); the C++ core is not instrumented (it is built as usual), so the guidance comes
from the Python layer, and the C++ paths are reached by the inputs' variety. Crashes in C++
(segfaults, aborts) are caught by libFuzzer's signal handlers all the same.

    python tests/fuzz/fuzz_api.py -atheris_runs=100000 -timeout=20 build/fuzz-corpus   # make fuzz
    python tests/fuzz/fuzz_api.py crash-...                                          # replay one
"""

from __future__ import annotations

import sys
import warnings

import cv2  # noqa: F401 - imported before instrumentation: only brickfit is instrumented
import numpy as np
import pybullet  # noqa: F401

import atheris

import brickfit
from brickfit.sim.camera import RgbdCamera
from brickfit.sim.noise import KinectNoise
from brickfit.sim.robot import Robot
from brickfit.sim.scene import BrickScene
from brickfit.trials import TrialConfig

DTYPES = [np.uint8, np.float32, np.float64, np.int32, np.uint16, np.bool_, np.int8, np.complex64]
DIMS = [0, 1, 2, 3, 4, 6, 48, 64, 100, 480, 640]
SPECIAL = [0.0, -0.0, 1.0, -1.0, 0.5, 2.0, 1e-30, 1e30, -1e30, np.inf, -np.inf, np.nan, 255.0, 3.0e38, 1e-3, 10.0]
COLOURS = list(brickfit.COLOURS)


class Finding(Exception):
    pass


def quiet(method):
    """The harness's own arithmetic on odd values (cos(inf), casts) warns; brickfit's must not."""
    def wrapped(*args, **kwargs):
        with np.errstate(all="ignore"), warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return method(*args, **kwargs)
    return wrapped


class Gen:
    """Arguments from the fuzzer's bytes."""

    def __init__(self, data: bytes) -> None:
        self.f = atheris.FuzzedDataProvider(data)

    def int(self, lo: int, hi: int) -> int:
        return self.f.ConsumeIntInRange(lo, hi)

    def bool(self) -> bool:
        return self.f.ConsumeBool()

    def pick(self, values):
        return self.f.PickValueInList(list(values))

    def number(self) -> float:
        k = self.int(0, 3)
        if k == 0:
            return float(self.pick(SPECIAL))
        if k == 1:
            return float(self.int(-1000, 1000))
        return self.f.ConsumeFloatInRange(-5.0, 5.0) if k == 2 else self.f.ConsumeRegularFloat()

    def value(self, dtype: np.dtype) -> object:
        if dtype.kind in "fc":
            return self.pick(SPECIAL)
        return np.array(self.int(-300, 300)).astype(dtype)  # wraps around, as a cast does

    @quiet
    def fill(self, a: np.ndarray) -> np.ndarray:
        mode = self.int(0, 4)
        if a.size == 0 or mode == 0:
            return a
        if mode == 1:
            a[...] = self.value(a.dtype)
        elif mode == 2:
            rng = np.random.default_rng(self.int(0, 2**16))
            a[...] = (rng.standard_normal(a.shape) * self.pick([1.0, 3.0, 100.0, 1e20])).astype(a.dtype) \
                if a.dtype.kind in "fc" else rng.integers(0, 256, a.shape).astype(a.dtype)
        else:
            flat = a.reshape(-1)
            for _ in range(self.int(1, 8)):
                i = self.int(0, flat.size - 1)
                flat[i] = self.value(a.dtype)
        return a

    @quiet
    def layout(self, a: np.ndarray) -> np.ndarray:
        k = self.int(0, 3)
        if k == 1 and a.ndim >= 2:
            return np.asfortranarray(a)
        if k == 2 and a.ndim >= 1 and a.shape[0] >= 2:
            return np.repeat(a, 2, axis=0)[::2]  # same shape, strided rows
        if k == 3 and a.ndim >= 2:
            return a.swapaxes(0, 1)
        return a

    @quiet
    def array(self, like: tuple[int, ...] | None = None, dtype=None) -> object:
        if self.int(0, 15) == 0:
            return self.pick([None, [], [[1, 2], [3]], "rgb", 3.0, [[np.nan] * 3] * 3, object()])
        if like is not None and self.bool():
            shape = tuple(like)
        else:
            shape = tuple(self.pick(DIMS) for _ in range(self.int(0, 4)))
        if int(np.prod(shape, dtype=np.int64)) > 640 * 480 * 4:
            shape = shape[:2]
        dt = dtype if dtype is not None and self.int(0, 3) else self.pick(DTYPES)
        return self.layout(self.fill(np.zeros(shape, dt)))

    @quiet
    def transform(self) -> object:
        k = self.int(0, 3)
        if k == 0:
            return self.array((4, 4), np.float64)
        T = np.eye(4)
        angle = self.number() if k == 1 else self.f.ConsumeFloatInRange(-3.2, 3.2)
        c, s = np.cos(angle), np.sin(angle)
        T[:3, :3] = [[c, -s, 0], [s, c, 0], [0, 0, 1]] if self.bool() else [[1, 0, 0], [0, c, -s], [0, s, c]]
        T[:3, 3] = [self.number() if k == 1 else self.f.ConsumeFloatInRange(-3, 3) for _ in range(3)]
        return T

    def camera(self) -> brickfit.CameraIntrinsics:
        if self.bool():
            w, h = self.pick([64, 80, 32]), self.pick([48, 60, 24])
            return brickfit.CameraIntrinsics(fx=52.5 * w / 64, fy=52.5 * w / 64, cx=(w - 1) / 2, cy=(h - 1) / 2,
                                             width=w, height=h)
        return brickfit.CameraIntrinsics(fx=self.number(), fy=self.number(), cx=self.number(), cy=self.number(),
                                         width=self.int(-2, 700), height=self.int(-2, 500))

    def brick(self) -> brickfit.Brick:
        if self.int(0, 3):
            return brickfit.Brick.mbzirc(self.pick(COLOURS) if self.int(0, 7) else "pink")
        hsv = brickfit.HsvRange(*(self.int(-10, 300) for _ in range(6))) if self.bool() else \
            brickfit.Brick.mbzirc("red").hsv
        return brickfit.Brick(self.pick(["red", "", "x" * 100]), self.number(), self.number(), self.number(),
                              self.number(), hsv)

    def configure(self, cfg: object, depth: int = 0) -> object:
        """Random values in random fields (recursing into nested configs)."""
        fields = [n for n in dir(cfg) if not n.startswith("_") and not callable(getattr(cfg, n))]
        for _ in range(self.int(0, 4)):
            name = self.pick(fields)
            value = getattr(cfg, name)
            if hasattr(value, "__dict__") or type(value).__module__ == "brickfit._core":
                if depth < 2 and not isinstance(value, (int, float, bool, str)):
                    setattr(cfg, name, self.configure(value, depth + 1))
                continue
            if isinstance(value, bool):
                setattr(cfg, name, self.bool())
            elif isinstance(value, int) and not isinstance(value, bool):
                setattr(cfg, name, self.int(-5, 100000) if self.int(0, 3) else self.int(-2**31, 2**31 - 1))
            elif isinstance(value, float):
                setattr(cfg, name, self.number())
            elif isinstance(value, (list, tuple)):
                setattr(cfg, name, [self.number() for _ in range(len(value) if self.int(0, 3) else self.int(0, 13))])
            elif isinstance(value, str):
                setattr(cfg, name, self.pick(["kf", "init", "single", "", "fast"]))
        return cfg

    @quiet
    def frame(self, cam: brickfit.CameraIntrinsics) -> tuple[object, object]:
        """A synthetic frame of the camera's size: a red patch on grey with plausible depth
        (holes and NaNs sometimes), or arrays of any kind."""
        if self.int(0, 4) == 0:
            return self.array((cam.height, cam.width, 3), np.uint8), self.array((cam.height, cam.width), np.float32)
        h, w = cam.height, cam.width
        rgb = np.full((h, w, 3), 110, np.uint8)
        depth = np.full((h, w), self.f.ConsumeFloatInRange(0.0, 6.0), np.float32)
        x0, y0 = self.int(-w // 4, w - 1), self.int(-h // 4, h - 1)
        x1, y1 = x0 + self.int(1, w), y0 + self.int(1, h)
        rgb[max(y0, 0):max(y1, 0), max(x0, 0):max(x1, 0)] = self.pick([(200, 20, 20), (20, 200, 20), (20, 20, 200),
                                                                          (230, 120, 10)])
        depth[max(y0, 0):max(y1, 0), max(x0, 0):max(x1, 0)] = self.f.ConsumeFloatInRange(0.1, 5.0)
        if self.bool():
            self.fill(depth)
        return self.layout(rgb), self.layout(depth)


def named(err: BaseException, names: list[str]) -> bool:
    text = str(err)
    return "incompatible function arguments" in text or "incompatible constructor arguments" in text \
        or any(n in text for n in names)


def call(fn, names: list[str], *args, **kwargs):
    """Calls fn; a ValueError / TypeError must name one of ``names``; returns None then."""
    try:
        return fn(*args, **kwargs)
    except (ValueError, TypeError) as e:
        if not named(e, names):
            raise Finding(f"{getattr(fn, '__qualname__', fn)}: {type(e).__name__} names none of {names}: {e}") from e
        return None


BRICK_NAMES = ["Brick", "colour", "length", "width", "height", "mass", "hsv", "HsvRange", "hue", "sat", "val"]
CONFIG_NAMES = ["config", "TrackerConfig", "ModelConfig", "IcpConfig", "RefineConfig", "KalmanConfig", "model",
                "icp", "refine", "kalman", "camera", "CameraIntrinsics", "brick", "Brick", "mode", "hsv"]


def fuzz_tracker(g: Gen) -> None:
    cam, brick = call(g.camera, ["CameraIntrinsics"]), call(g.brick, BRICK_NAMES)
    if cam is None or brick is None:
        return
    cfg = call(g.configure, CONFIG_NAMES, brickfit.TrackerConfig()) if g.bool() else None
    tracker = call(brickfit.Tracker, CONFIG_NAMES, cam, brick, g.pick(["kf", "init", "single", "kf", "x"]), cfg)
    if tracker is None:
        return
    stamp = 0.0
    for _ in range(g.int(1, 6)):
        rgb, depth = g.frame(cam)
        T = g.transform() if g.bool() else None
        stamp += g.f.ConsumeFloatInRange(-0.01, 0.2)
        est = call(tracker.update, ["rgb", "depth", "T_world_camera", "stamp"], rgb, depth, T,
                   g.pick([None, stamp, np.nan]))
        if est is not None:
            if est.valid and not np.isfinite(est.pose).all():
                raise Finding(f"a valid estimate with a non-finite pose: {est}")
            est.times, est.pose_covariance, est.state, repr(est)  # noqa: B018 - every getter runs
        k = g.int(0, 5)
        if k == 0:
            tracker.reset()
        elif k == 1:
            call(tracker.thesis_rms, ["depth"], g.array((cam.height, cam.width), np.float32))
        elif k == 2:
            tracker.mask(), tracker.scene_points(), tracker.model_points()


def fuzz_segmenter(g: Gen) -> None:
    seg = call(brickfit.Segmenter, ["budget", "Segmenter"], g.pick([0, 0, 1, 64, 4096, -1, 10**9])) \
        if g.bool() else brickfit.Segmenter()
    if seg is None:
        return
    for _ in range(g.int(1, 3)):  # sizes that disagree between calls: the crash this issue found
        cam = call(g.camera, ["CameraIntrinsics"])
        if cam is None:
            return
        rgb, depth = g.frame(cam) if g.bool() else (g.array(), g.array())
        roi = g.pick([None, (0, 0, 10, 10), (-5, -5, 3, 3), (0, 0, 0, 0), (10**6, 10**6, 5, 5), "roi"])
        call(seg.segment, ["rgb", "hsv", "roi", "min_pixels", "erosion"], rgb, brickfit.Brick.mbzirc("red").hsv, roi,
             g.int(-5, 100), g.int(-3, 50))
        call(seg.back_project, ["depth", "camera", "max_points", "min_depth", "max_depth"], depth, cam,
             g.int(-5, 1000), g.number(), g.number())
        call(seg.mask, ["height", "width"], g.int(-5, 700), g.int(-5, 700))
        seg.outline(), seg.clipped_by_region()
    call(brickfit.segment, ["rgb", "brick", "depth", "camera", "roi", "min_pixels", "max_points", "erosion"],
         g.array(), brickfit.Brick.mbzirc("red"), g.array() if g.bool() else None, call(g.camera, ["Camera"]))


def fuzz_multi(g: Gen) -> None:
    """The many-bricks API: ColourLabeller and MultiTracker on odd frames, configs and poses."""
    cam = call(g.camera, ["CameraIntrinsics"])
    if cam is None:
        return
    windows = [brickfit.Brick.mbzirc(c).hsv for c in brickfit.COLOURS][: g.int(0, 4)] + \
        ([brickfit.HsvRange(0, 179)] * g.int(0, 6) if g.bool() else [])
    lab = call(brickfit.ColourLabeller, ["windows"], windows)
    if lab is not None:
        rgb, depth = g.frame(cam)
        comps = call(lab.label, ["rgb", "step", "min_samples"], rgb, g.pick([1, 2, 3, 0, -1, 65]), g.int(-2, 50))
        if comps:
            call(lab.points, ["component", "depth", "camera"], g.int(-1, len(comps)), depth, cam, g.number(),
                 g.number(), g.number(), g.number())
        lab.codes()
    cfg = brickfit.MultiConfig()
    if g.bool():
        name = g.pick(["step", "min_samples", "birth_frames", "gate", "coast_s", "motion", "max_depth",
                       "occluded_below", "depth_jump"])
        setattr(cfg, name, g.pick([0, -1, 2, 0.5, np.nan, np.inf, "x", True, 10**9]))
    mt = call(brickfit.MultiTracker, ["camera", "bricks", "config", "MultiConfig", "T_world_camera"], cam,
              g.pick([None, [brickfit.Brick.mbzirc("red")], [], "red", [brickfit.Brick.mbzirc("red"), 3]]), cfg,
              g.transform() if g.bool() else None)
    if mt is None:
        return
    stamp = 0.0
    for _ in range(g.int(1, 4)):
        rgb, depth = g.frame(cam)
        stamp += g.f.ConsumeFloatInRange(-0.01, 0.2)
        tracks = call(mt.update, ["rgb", "depth", "T_world_camera", "stamp"], rgb, depth,
                      g.transform() if g.bool() else None, g.pick([None, stamp, np.nan]))
        for tr in tracks or []:
            if tr.valid and not (np.isfinite(tr.pose).all() and np.isfinite(tr.covariance).all()):
                raise Finding(f"a valid track with a non-finite pose or covariance: {tr}")
        if g.int(0, 4) == 0:
            mt.reset()


def points(g: Gen) -> object:
    if g.bool():
        n = g.pick([0, 1, 2, 3, 10, 200])
        return g.fill(np.random.default_rng(n).normal([0, 0, 1], 0.1, (n, 3)).astype(g.pick([np.float32, np.float64])))
    return g.array((g.pick([0, 5, 100]), 3), np.float32)


def fuzz_steps(g: Gen) -> None:
    brick = call(g.brick, BRICK_NAMES)
    if brick is None:
        return
    k = g.int(0, 5)
    guess = g.transform()
    if k == 0:
        call(brickfit.generate_model, ["brick", "T_camera_brick", "config", "ModelConfig"], brick, guess,
             call(g.configure, CONFIG_NAMES, brickfit.ModelConfig()))
    elif k == 1:
        call(brickfit.icp, ["scene_camera", "model_brick", "T_camera_brick_guess", "config", "IcpConfig"],
             points(g), points(g), guess, call(g.configure, CONFIG_NAMES, brickfit.IcpConfig()))
    elif k == 2:
        call(brickfit.icp_to_brick, ["scene_camera", "brick", "T_camera_brick_guess", "config", "ModelConfig",
                                     "IcpConfig"], points(g), brick, guess)
    elif k == 3:
        cam = call(g.camera, ["CameraIntrinsics"])
        if cam is not None:
            call(brickfit.refine_pose, ["scene_camera", "outline_px", "brick", "camera", "T_camera_brick_guess",
                                        "config", "RefineConfig"], points(g), g.array((g.pick([0, 4, 50]), 2), np.float32),
                 brick, cam, guess, call(g.configure, CONFIG_NAMES, brickfit.RefineConfig()))
    elif k == 4:
        R = g.transform()
        R = R[:3, :3] if isinstance(R, np.ndarray) and R.shape == (4, 4) else R
        call(brickfit.initial_yaw, ["points_camera", "R_world_camera"], points(g), R)
        call(brickfit.initial_pose, ["points_camera", "R_world_camera", "yaw", "brick", "model"], points(g), R,
             g.number(), brick)
    else:
        for fn, names, args in ((brickfit.pose_to_transform, ["pose"], (g.array((6,), np.float64),)),
                                (brickfit.transform_to_pose, ["T_camera_brick"], (g.transform(),)),
                                (brickfit.centre_error, ["T_estimated", "T_true"], (g.transform(), g.transform())),
                                (brickfit.long_axis_error, ["T_estimated", "T_true"], (g.transform(), g.transform())),
                                (brickfit.default_T_world_camera, ["pitch"], (g.number(),))):
            call(fn, names, *args)


def fuzz_kalman(g: Gen) -> None:
    kf = call(brickfit.KalmanFilter, CONFIG_NAMES, call(g.configure, CONFIG_NAMES, brickfit.KalmanConfig()))
    if kf is None:
        return
    for _ in range(g.int(1, 8)):
        k = g.int(0, 3)
        if k == 0:
            call(kf.reset, ["pose"], g.array((6,), np.float64))
        elif k == 1:
            call(kf.predict, ["dt"], g.number())
        elif k == 2:
            call(kf.update, ["measured"], g.array((6,), np.float64))
        else:
            call(kf.innovation, ["measured"], g.array((6,), np.float64))
        kf.pose, kf.state, kf.covariance  # noqa: B018


SCENE: list[BrickScene] = []


def fuzz_sim(g: Gen) -> None:
    k = g.int(0, 15)
    if k == 0:  # a client of its own: rarely (tens of milliseconds)
        scene = call(BrickScene, ["renderer", "gravity", "client"], None, g.number(),
                     g.pick(["tiny", "auto", "egl", "gpu"]))
        if scene is not None:
            scene.close()
        return
    if k == 2:  # the robot, in a scene of its own (loading it takes tens of milliseconds)
        with BrickScene(renderer="tiny") as other:
            robot = call(Robot, ["scene", "x", "y", "yaw"], other, g.number(), g.number(), g.number())
            if robot is not None:
                robot.close()
        return
    if k == 3:  # a trial's settings
        fields = {"distance": (g.number(), g.number()), "lateral": g.number(), "yaw_deg": g.number(),
                  "prior_error": g.number(), "width": g.int(-5, 5000), "height": g.int(-5, 5000), "fps": g.number(),
                  "timeout": g.number(), "odometry_drift": g.number(), "seed": g.int(-5, 2**40),
                  "renderer": g.pick(["auto", "tiny", "x"]), "strategy": g.pick(["paper", "nonstop", "fast"]),
                  "colour": g.pick(COLOURS + ["pink"])}
        chosen = {n: v for n, v in fields.items() if g.bool()}
        call(TrialConfig, list(fields) + ["width, height"], **chosen)
        return
    if not SCENE:
        SCENE.append(BrickScene(renderer="tiny"))
    scene = SCENE[0]
    noise = call(KinectNoise, ["baseline", "disparity_step", "min_range", "max_range", "max_incidence"],
                 **{n: g.number() for n in ("baseline", "disparity_step", "min_range", "max_range") if g.bool()}) \
        if g.bool() else None
    cam = call(g.camera, ["CameraIntrinsics"])
    if cam is None or cam.width * cam.height > 100 * 100:
        return
    camera = call(RgbdCamera, ["intrinsics", "noise", "seed", "renderer", "near", "far"], cam, noise,
                  g.int(0, 2**31), g.pick(["tiny", "auto", "x"]), g.number(), g.number())
    if camera is not None:
        call(camera.render, ["T_world_camera", "stamp", "scene"], scene, g.transform(), g.number())
    if k == 1:  # in a scene of its own: the shared one stays as it is
        with BrickScene(renderer="tiny") as other:
            call(other.add_brick, ["brick", "T_world_brick", "rgba", "plate"], brickfit.Brick.mbzirc("red"),
                 g.transform(), None, g.number())


TARGETS = [fuzz_tracker, fuzz_tracker, fuzz_segmenter, fuzz_steps, fuzz_steps, fuzz_kalman, fuzz_sim, fuzz_multi]


def test_one_input(data: bytes) -> None:
    g = Gen(data)
    g.pick(TARGETS)(g)


def main() -> None:
    warnings.simplefilter("error")  # a warning (a complex value cast to real, say) is a finding too
    # Every loaded function's bytecode, this harness's and brickfit's included (an editable
    # install imports brickfit through a custom loader, which instrument_imports skips).
    atheris.instrument_all()
    atheris.Setup(sys.argv, test_one_input)
    atheris.Fuzz()


if __name__ == "__main__":
    main()
