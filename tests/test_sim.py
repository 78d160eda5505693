"""The rendered RGB-D camera: aligned geometry, the noise model, determinism."""

import numpy as np
import pytest

import brickfit
from brickfit.sim import BrickScene, KinectNoise, RgbdCamera, look_at
from brickfit.sim.noise import incidence_angle
from brickfit.sim.scene import brick_on_ground


@pytest.fixture(scope="module")
def scene(red):
    s = BrickScene()
    body = s.add_brick(red, brick_on_ground(red, 1.0, 0.1, 0.5))
    yield s, body
    s.close()


def test_look_at_gives_an_optical_frame():
    T = look_at([0, 0, 0.7], [1, 0, 0])
    R = T[:3, :3]
    assert R.T @ R == pytest.approx(np.eye(3))
    assert np.linalg.det(R) == pytest.approx(1.0)
    assert R[:, 2] == pytest.approx(np.array([1, 0, -0.7]) / np.hypot(1, 0.7))  # z forward
    assert R[2, 0] == pytest.approx(0.0)  # x level (no roll)
    assert R[2, 1] < 0  # y points down


@pytest.mark.parametrize("renderer", ["auto", "tiny"])
def test_depth_is_aligned_with_colour_and_the_truth(red, camera, renderer):
    """Noise off: the brick's pixels back-project onto the true box surface."""
    with BrickScene(renderer=renderer) as s:
        body = s.add_brick(red, brick_on_ground(red, 1.0, 0.1, 0.5))
        cam = RgbdCamera(camera, noise=None, renderer=renderer)
        frame = cam.render(s, look_at([0, 0, 0.7], [1, 0, 0]))
    truth = frame.T_camera_brick[body]
    seg = brickfit.segment(frame.rgb, red, frame.depth, camera, erosion=1)
    assert seg.pixel_count > 3000
    T = np.linalg.inv(truth)
    p = seg.points @ T[:3, :3].T + T[:3, 3]
    half = np.array([red.length, red.width, red.height]) / 2
    off_surface = np.min(np.abs(np.abs(p) - half), axis=1)
    assert np.percentile(off_surface, 99) < 0.002
    assert np.all(np.abs(p) < half + 0.002)


def test_ground_truth_comes_with_every_frame(scene, camera):
    s, body = scene
    T_world_camera = look_at([0.2, -0.1, 0.8], [1, 0, 0])
    frame = RgbdCamera(camera, seed=1).render(s, T_world_camera, stamp=0.5)
    assert frame.stamp == 0.5
    assert frame.T_world_camera == pytest.approx(T_world_camera)
    assert frame.T_world_camera @ frame.T_camera_brick[body] == pytest.approx(s.T_world_brick(body))
    assert frame.rgb.shape == (480, 640, 3) and frame.rgb.dtype == np.uint8
    assert frame.depth.shape == (480, 640) and frame.depth.dtype == np.float32


def test_noise_is_seeded(scene, camera):
    s, _ = scene
    T = look_at([0, 0, 0.7], [1, 0, 0])
    a = RgbdCamera(camera, seed=3).render(s, T).depth
    b = RgbdCamera(camera, seed=3).render(s, T).depth
    c = RgbdCamera(camera, seed=4).render(s, T).depth
    assert np.array_equal(a, b)
    assert not np.array_equal(a, c)


def test_axial_noise_matches_the_kinect_model(camera):
    """A wall 1.5 m ahead, seen square on: sigma_z = 0.0012 + 0.0019 (1.5 - 0.4)^2 = 3.5 mm,
    plus the disparity step (z^2 / (f b) / 8 = 7.1 mm, uniform: 2.1 mm std): about 4.1 mm."""
    wall = brickfit.Brick("wall", 0.1, 3.0, 3.0, 1.0, brickfit.HsvRange(0, 10))
    with BrickScene() as s:
        s.add_brick(wall, np.array([[1, 0, 0, 1.55], [0, 1, 0, 0], [0, 0, 1, 1.0], [0, 0, 0, 1]]))
        T = look_at([0, 0, 1.0], [1, 0, 1.0])
        exact = RgbdCamera(camera, noise=None).render(s, T).depth
        noisy = RgbdCamera(camera, noise=KinectNoise(lateral=False), seed=1).render(s, T).depth
    centre = (slice(140, 340), slice(220, 420))
    assert exact[centre] == pytest.approx(1.5, abs=1e-3)
    std = np.std(noisy[centre] - exact[centre])
    assert 0.0033 < std < 0.0050


def test_no_data_out_of_range_and_at_grazing_angles(camera):
    noise = KinectNoise()
    depth = np.full((480, 640), 1.0, np.float32)
    depth[:100] = 6.0                          # beyond 4.5 m
    depth[100:140] = 0.3                       # nearer than 0.5 m
    out = noise.apply(depth, camera.fx, camera.fy, camera.cx, camera.cy, np.random.default_rng(0))
    assert np.all(out[:95] == 0) and np.all(out[105:135] == 0)
    assert np.all(out[200:] > 0.9)
    # A plane seen at ~85 degrees from its normal returns nothing.
    v = (np.arange(480) - camera.cy)[:, None] / camera.fy
    u = (np.arange(640) - camera.cx)[None, :] / camera.fx
    slope = np.tan(np.radians(85.0))
    z = 1.0 / (1.0 - slope * u + 0 * v)        # the plane x = (z - 1) / slope
    z = np.where(z > 0, z, 0).astype(np.float32)
    theta = incidence_angle(z.astype(np.float64), camera.fx, camera.fy, camera.cx, camera.cy)
    assert np.median(theta[200:280, 300:340]) > np.radians(80)


def test_bad_camera_arguments(scene, camera):
    s, _ = scene
    with pytest.raises(ValueError, match="renderer"):
        RgbdCamera(camera, renderer="vulkan")
    with pytest.raises(ValueError, match="T_world_camera"):
        RgbdCamera(camera).render(s, np.eye(3))
    with pytest.raises(ValueError, match="plate"):
        s.add_brick(brickfit.Brick.mbzirc("red"), np.eye(4), plate=2.0)
    with pytest.raises(ValueError, match="target"):
        look_at([0, 0, 1], [0, 0, 0])


def test_a_painted_appearance_desaturates_the_brick_and_leaves_depth_alone(scene, camera, red):
    from brickfit.sim.faults import brick_mask, painted_foam

    s, body = scene
    T = look_at([0, 0, 0.7], [1, 0, 0])
    plain = RgbdCamera(camera, seed=3).render(s, T)
    painted = RgbdCamera(camera, seed=3, appearance=painted_foam()).render(s, T)
    assert np.array_equal(plain.depth, painted.depth)  # its own random stream: the depth noise is the same
    mask = brick_mask(camera, red, plain.T_camera_brick[body])

    def saturation(rgb):
        px = rgb[mask].astype(float)
        return np.mean((px.max(axis=1) - px.min(axis=1)) / np.maximum(px.max(axis=1), 1))

    assert 0.5 * saturation(plain.rgb) < saturation(painted.rgb) < 0.85 * saturation(plain.rgb)  # chroma x0.6
    ground = ~mask
    assert np.abs(painted.rgb[ground].astype(float) - plain.rgb[ground]).mean() < 6  # sensor noise only
    assert np.array_equal(RgbdCamera(camera, seed=3).render(s, T).rgb, plain.rgb)  # none: the rendering as it is
    with pytest.raises(TypeError, match="appearance: expected a function"):
        RgbdCamera(camera, appearance="painted")


def test_skipping_the_default_texture_mipmaps_gives_the_same_images(red, camera):
    """The EGL renderer spared regenerating its white default texture's mipmaps (the
    default, brickfit.sim.egl) renders what it renders regenerating them: colours and depth
    bit for bit, from poses that see the brick, its plate, the robot's arm, the ground and the
    background past the far plane, at two image sizes, the two kinds alternating in one scene
    while the arm moves (so each image follows one of the other kind). The renderer's first two
    images of a scene differ from its later ones whichever the setting (they are rendered
    both ways too, before: the same)."""
    from brickfit.sim import egl
    from brickfit.sim.robot import Robot

    with BrickScene(renderer="egl") as s:
        s.add_brick(red, brick_on_ground(red, 1.2, 0.1, 0.5), plate=0.8)
        robot = Robot(s)
        try:
            small = brickfit.CameraIntrinsics(fx=262.5, fy=262.5, cx=159.5, cy=119.5, width=320, height=240)
            poses = [look_at([0, 0, 0.9], [1.2, 0.1, 0]), look_at([0.8, 0.3, 0.5], [1.2, 0.1, 0.05]),
                     look_at([-2.0, 0.0, 0.6], [8.0, 0.5, 0.4]), look_at([1.5, 0.6, 1.0], [0.0, 0.0, 0.3])]
            warm_up = [RgbdCamera(camera, noise=None, skip_mipmaps=skip).render(s, poses[0]) for skip in (True, False)]
            assert np.array_equal(warm_up[0].rgb, warm_up[1].rgb)
            background = 0
            for i, T in enumerate(poses * 2):
                robot.set_arm([0.2 * i, 1.2 - 0.1 * i, -2.2, 0.0, 0.6, 0.0], hold=True)
                k = camera if i % 2 == 0 else small
                skip, full = RgbdCamera(k, noise=None), RgbdCamera(k, noise=None, skip_mipmaps=False)
                a, b, c = skip.render(s, T), full.render(s, T), skip.render(s, T)
                assert s.egl_default_textures, "the renderer's default texture was not found"
                assert [egl.max_level(t) for t in s.egl_default_textures] == [0], "the skip is not on"
                assert np.array_equal(a.rgb, b.rgb) and np.array_equal(a.rgb, c.rgb), f"pose {i}"
                assert np.array_equal(a.depth.view(np.uint32), b.depth.view(np.uint32)), f"pose {i}"
                background += int(np.count_nonzero(a.depth == 0))
            assert background > 1000  # the background's colour was compared too
            full.render(s, T)
            assert [egl.max_level(t) for t in s.egl_default_textures] == [egl.DEFAULT_MAX_LEVEL]
        finally:
            robot.close()
    assert egl._gl() is not None
