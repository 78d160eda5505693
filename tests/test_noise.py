"""The depth noise model (brickfit.sim.noise, its arithmetic in the C++ core) against the
formulas written plainly with numpy (the model as first written, kept here as the reference):
the same noisy depth for the same random draws, on rendered frames and on synthetic ones with
edges, holes, grazing planes and out-of-range depth.

"The same": bit for bit but where the incidence angle's arccos (the C library's in C++,
numpy's own, vectorised, where the CPU has AVX-512) differs in its last bit and that flips a
rounding (the lateral shift's, the disparity's): at most 1 in 10,000 pixels. Measured on a
2-core AVX-512 machine: the angle within 1 ulp (the test allows 2), no noisy pixel different."""

import numpy as np
import pytest

import brickfit
from brickfit.sim import BrickScene, KinectNoise, RgbdCamera, look_at
from brickfit.sim.noise import incidence_angle
from brickfit.sim.scene import PLATE_SHARE, brick_on_ground


def reference_incidence_angle(depth, fx, fy, cx, cy):
    h, w = depth.shape
    u = (np.arange(w) - cx) / fx
    v = (np.arange(h) - cy) / fy
    X = depth * u[None, :]
    Y = depth * v[:, None]
    P = np.stack([X, Y, depth], axis=-1)
    du = np.gradient(P, axis=1)
    dv = np.gradient(P, axis=0)
    n = np.cross(du, dv)
    n_norm = np.linalg.norm(n, axis=-1)
    ray = np.stack([np.broadcast_to(u[None, :], (h, w)), np.broadcast_to(v[:, None], (h, w)),
                    np.ones((h, w))], axis=-1)
    ray_norm = np.linalg.norm(ray, axis=-1)
    cos = np.abs(np.sum(n * ray, axis=-1)) / np.maximum(n_norm * ray_norm, 1e-12)
    theta = np.arccos(np.clip(cos, 0.0, 1.0))
    return np.where(n_norm > 0, theta, 0.0)


def reference_apply(self, depth, fx, fy, cx, cy, rng):
    z = depth.astype(np.float64)
    valid = np.isfinite(z) & (z > 0)
    h, w = z.shape
    theta = reference_incidence_angle(np.where(valid, z, 0.0), fx, fy, cx, cy)
    theta = np.clip(theta, 0.0, np.pi / 2 - 1e-3)
    out = z.copy()
    if self.lateral:
        sigma_l = 0.8 + 0.035 * theta / (np.pi / 2 - theta)
        du = np.rint(rng.standard_normal((h, w)) * sigma_l).astype(np.int64)
        dv = np.rint(rng.standard_normal((h, w)) * sigma_l).astype(np.int64)
        uu = np.clip(np.arange(w)[None, :] + du, 0, w - 1)
        vv = np.clip(np.arange(h)[:, None] + dv, 0, h - 1)
        out = out[vv, uu]
        valid = valid[vv, uu]
        theta = theta[vv, uu]
    if self.axial:
        zc = np.where(valid, out, 1.0)
        sigma_z = (0.0012 + 0.0019 * (zc - 0.4) ** 2
                   + (0.0001 / np.sqrt(zc)) * theta**2 / (np.pi / 2 - theta) ** 2)
        out = out + rng.standard_normal((h, w)) * sigma_z
    if self.quantise:
        disparity = fx * self.baseline / np.where(valid & (out > 0), out, 1.0)
        disparity = np.maximum(np.round(disparity / self.disparity_step), 1.0) * self.disparity_step
        out = fx * self.baseline / disparity
    keep = valid & (out >= self.min_range) & (out <= self.max_range) & (theta <= self.max_incidence)
    return np.where(keep, out, 0.0).astype(np.float32)


def assert_same_noise(a, b, what=""):
    assert a.dtype == b.dtype == np.float32 and a.shape == b.shape
    differ = int(np.count_nonzero(a.view(np.uint32) != b.view(np.uint32)))
    assert differ <= 1e-4 * a.size, f"{what}: {differ} of {a.size} pixels differ"


def assert_same_angle(a, b):
    """Within 2 units in the last place (arccos: the C library's against numpy's)."""
    assert a.shape == b.shape and a.dtype == b.dtype == np.float64
    assert np.all(np.abs(a.view(np.int64) - b.view(np.int64)) <= 2)


def synthetic_depths(rng, h=120, w=160):
    """Planes at several slants, steps, holes, NaN and inf, too near and too far, noise."""
    fx = 131.25
    v = (np.arange(h) - (h - 1) / 2)[:, None] / fx
    u = (np.arange(w) - (w - 1) / 2)[None, :] / fx
    for slope in (0.0, 0.5, 3.0, 11.4, 40.0):
        z = 1.0 / (1.0 - slope * u * 0.1 + 0 * v)
        yield np.where(z > 0, z, 0).astype(np.float32)
    z = rng.uniform(0.2, 6.0, (h, w)).astype(np.float32)
    z[rng.uniform(size=(h, w)) < 0.2] = 0.0
    z[5, 7], z[9, 2], z[0, 0], z[-1, -1] = np.nan, np.inf, -1.0, 30.0
    yield z
    step = np.full((h, w), 1.2, np.float32)
    step[:, w // 2:] = 2.7
    step[h // 3:, :] += 0.001 * np.arange(w, dtype=np.float32)
    yield step


@pytest.mark.parametrize("model", [KinectNoise(), KinectNoise(lateral=False), KinectNoise(axial=False),
                                   KinectNoise(quantise=False), KinectNoise(lateral=False, axial=False),
                                   KinectNoise(min_range=0.3, max_range=8.0, max_incidence=np.radians(70.0))],
                         ids=["default", "no-lateral", "no-axial", "no-quantise", "quantise-only", "ranges"])
def test_the_noise_is_the_reference_on_synthetic_depth(model):
    fx = fy = 131.25
    cx, cy = 79.5, 59.5
    for i, depth in enumerate(synthetic_depths(np.random.default_rng(7))):
        a = model.apply(depth, fx, fy, cx, cy, np.random.default_rng(i))
        b = reference_apply(model, depth, fx, fy, cx, cy, np.random.default_rng(i))
        assert_same_noise(a, b, f"depth image {i}")
        z = np.where(np.isfinite(depth) & (depth > 0), depth.astype(np.float64), 0.0)
        assert_same_angle(incidence_angle(z, fx, fy, cx, cy), reference_incidence_angle(z, fx, fy, cx, cy))


def test_the_noise_is_the_reference_on_rendered_frames():
    """Frames of the trials' scene (a brick with its plate, the ground to the horizon) at the
    trials' 640x480, from a few poses; and the random stream is left where the reference
    leaves it (the next frame's draws are the same)."""
    camera = brickfit.CameraIntrinsics(fx=525.0, fy=525.0, cx=319.5, cy=239.5, width=640, height=480)
    brick = brickfit.Brick.mbzirc("red")
    model = KinectNoise()
    with BrickScene() as scene:
        scene.add_brick(brick, brick_on_ground(brick, 1.6, 0.1, 0.4), plate=PLATE_SHARE)
        exact = RgbdCamera(camera, noise=None)
        poses = [look_at([0.0, 0.0, 0.8], [1.6, 0.1, 0.0]), look_at([0.9, -0.2, 0.5], [1.6, 0.1, 0.1]),
                 look_at([1.3, 0.1, 0.45], [1.6, 0.1, 0.0]), look_at([-1.0, 0.5, 0.4], [3.0, 0.0, 0.3])]
        ra, rb = np.random.default_rng(11), np.random.default_rng(11)
        for T in poses:
            depth = exact.render(scene, T).depth
            a = model.apply(depth, camera.fx, camera.fy, camera.cx, camera.cy, ra)
            b = reference_apply(model, depth, camera.fx, camera.fy, camera.cx, camera.cy, rb)
            assert np.count_nonzero(b) > 1000
            assert_same_noise(a, b, "rendered")
        assert ra.standard_normal() == rb.standard_normal()


@pytest.mark.parametrize("shape", [(2, 2), (5, 3), (33, 17), (64, 40), (97, 130)])
def test_the_noise_is_the_reference_at_any_size_and_layout(shape):
    """Images from 2 x 2 up, odd and even sizes; and a transposed (not C-contiguous) depth image."""
    h, w = shape
    rng = np.random.default_rng(h * 1000 + w)
    depth = rng.uniform(0.3, 5.0, (h, w)).astype(np.float32)
    depth[rng.uniform(size=(h, w)) < 0.1] = 0.0
    fx, cx, cy = 0.8 * w + 10.0, (w - 1) / 2, (h - 1) / 2
    for d in (depth, np.ascontiguousarray(depth.T).T):
        a = KinectNoise().apply(d, fx, fx, cx, cy, np.random.default_rng(3))
        b = reference_apply(KinectNoise(), d, fx, fx, cx, cy, np.random.default_rng(3))
        assert_same_noise(a, b, f"{shape}")
        z = np.where(d > 0, d.astype(np.float64), 0.0)
        zt = np.asfortranarray(z)
        assert_same_angle(incidence_angle(zt, fx, fx, cx, cy), reference_incidence_angle(z, fx, fx, cx, cy))


@pytest.mark.parametrize("depth", [np.zeros(5, np.float32), np.zeros((1, 5), np.float32), np.zeros((4, 1), np.float32),
                                   np.zeros((2, 2, 2), np.float32)], ids=["1-d", "one row", "one column", "3-d"])
def test_a_depth_image_the_noise_cannot_take_is_refused_naming_it(depth):
    with pytest.raises(ValueError, match="depth"):
        KinectNoise().apply(depth, 100.0, 100.0, 2.0, 2.0, np.random.default_rng(0))
