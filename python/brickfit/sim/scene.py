"""A pybullet world with a ground plane and MBZIRC bricks (sizes: docs/bricks_and_sensor.md)."""

from __future__ import annotations

import contextlib
import os
import pkgutil
import sys
from typing import Iterator, Literal, Optional

import numpy as np
import numpy.typing as npt
import pybullet

from brickfit import _core
from brickfit.geometry import as_transform, planar_transform

# Display colours (linear RGBA) whose hues fall inside each brick's HSV window.
BRICK_RGBA: dict[str, tuple[float, float, float, float]] = {
    "red": (0.85, 0.08, 0.08, 1.0),
    "green": (0.10, 0.70, 0.15, 1.0),
    "blue": (0.10, 0.25, 0.85, 1.0),
    "orange": (1.00, 0.50, 0.05, 1.0),
}
GROUND_RGBA = (0.55, 0.55, 0.50, 1.0)
GROUND_HALF = (25.0, 25.0, 0.05)  # m, the ground box's half extents (its top at z = 0)
MAX_GROUND_TILES = 16  # pieces of a cut ground (BrickScene.cut_ground): pybullet's limit for one shape array
PLATE_RGBA = (0.95, 0.95, 0.95, 1.0)
PLATE_THICKNESS = 0.0006  # m, the steel plate (MBZIRC's 0.6 mm, docs)
PLATE_SHARE = 0.8         # of the top face's length and width the plate covers in the trials


RENDERERS: tuple[str, ...] = ("auto", "egl", "tiny")


def require_renderer(renderer: object) -> None:
    """A ValueError naming `renderer` unless it is one of RENDERERS."""
    if renderer not in RENDERERS:
        raise ValueError(f"renderer: expected 'auto', 'egl' or 'tiny', got {renderer!r}")


def transform_from_pybullet(position, orientation) -> npt.NDArray[np.float64]:
    T = np.eye(4)
    T[:3, :3] = np.asarray(pybullet.getMatrixFromQuaternion(orientation)).reshape(3, 3)
    T[:3, 3] = position
    return T


def pybullet_from_transform(T: npt.ArrayLike) -> tuple[list[float], list[float]]:
    T = np.asarray(T, dtype=np.float64)
    R = T[:3, :3]
    # Rotation matrix to quaternion (x, y, z, w), robust branch on the trace.
    tr = np.trace(R)
    if tr > 0:
        s = 2.0 * np.sqrt(tr + 1.0)
        q = [(R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s, 0.25 * s]
    else:
        i = int(np.argmax(np.diag(R)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * np.sqrt(1.0 + R[i, i] - R[j, j] - R[k, k])
        q = [0.0, 0.0, 0.0, (R[k, j] - R[j, k]) / s]
        q[i] = 0.25 * s
        q[j] = (R[j, i] + R[i, j]) / s
        q[k] = (R[k, i] + R[i, k]) / s
    return list(T[:3, 3]), q


def brick_on_ground(brick: _core.Brick, x: float, y: float, yaw: float) -> npt.NDArray[np.float64]:
    """T_world_brick of a brick lying flat (its z up) at (x, y) with the given yaw."""
    return planar_transform(x, y, brick.height / 2, yaw)


@contextlib.contextmanager
def quiet_native_output(enabled: bool = True) -> Iterator[None]:
    """Silences what native code prints to the process's stdout and stderr meanwhile.

    pybullet's EGL plugin prints its GL vendor on every rendered frame. This redirects the
    file descriptors, so it applies to the whole process (other threads' output included)."""
    if not enabled:
        yield
        return
    sys.stdout.flush()
    sys.stderr.flush()
    saved = [os.dup(1), os.dup(2)]
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 1)
        os.dup2(devnull, 2)
        yield
    finally:
        os.dup2(saved[0], 1)
        os.dup2(saved[1], 2)
        for fd in (*saved, devnull):
            os.close(fd)


def load_egl_renderer(client: int) -> bool:
    """Loads pybullet's EGL renderer plugin into the client; False when it is not available.

    It must be loaded before the bodies are created: the plugin only sees visual shapes that
    are made after it."""
    loader = pkgutil.get_loader("eglRenderer")
    if loader is None:
        return False
    try:
        with quiet_native_output():
            return pybullet.loadPlugin(loader.get_filename(), "_eglRendererPlugin", physicsClientId=client) >= 0
    except pybullet.error:
        return False


class BrickScene:
    """Ground plane (world z = 0, z up) and bricks, in a headless pybullet client.

    ``renderer``: ``"auto"`` loads the EGL renderer when it is available, ``"egl"`` requires
    it, ``"tiny"`` does without (pybullet's software renderer only). ``quiet``: silence the
    EGL plugin's console messages (see :func:`quiet_native_output`).
    """

    def __init__(
        self,
        client: Optional[int] = None,
        gravity: float = -9.81,
        renderer: Literal["auto", "egl", "tiny"] = "auto",
        quiet: bool = True,
    ) -> None:
        require_renderer(renderer)
        if isinstance(gravity, bool) or not isinstance(gravity, (int, float)) or not abs(gravity) < 1000.0:
            raise ValueError(f"gravity: expected a finite acceleration in m/s^2 (|g| < 1000), got {gravity!r}")
        if client is not None and (isinstance(client, bool) or not isinstance(client, int) or client < 0):
            raise TypeError(f"client: expected a pybullet client id (int >= 0) or None, got {client!r}")
        self.quiet = quiet
        self.owns_client = client is None
        self.client = pybullet.connect(pybullet.DIRECT) if client is None else client
        self.egl = renderer != "tiny" and load_egl_renderer(self.client)
        if renderer == "egl" and not self.egl:
            raise RuntimeError("renderer 'egl': pybullet's EGL renderer plugin could not be loaded")
        pybullet.setGravity(0, 0, gravity, physicsClientId=self.client)
        ground_col = pybullet.createCollisionShape(pybullet.GEOM_BOX, halfExtents=GROUND_HALF,
                                                   physicsClientId=self.client)
        ground_vis = pybullet.createVisualShape(pybullet.GEOM_BOX, halfExtents=GROUND_HALF,
                                                rgbaColor=GROUND_RGBA, physicsClientId=self.client)
        self.ground = pybullet.createMultiBody(0.0, ground_col, ground_vis, [0, 0, -GROUND_HALF[2]],
                                               physicsClientId=self.client)
        self._ground_col = ground_col
        # the ground's visual holes (cut_ground): the frame they are given in, and the rectangles
        self.ground_holes: list[tuple[float, float, float, float]] = []
        self.T_world_holes: Optional[npt.NDArray[np.float64]] = None
        self.bricks: dict[int, _core.Brick] = {}
        self.plates: dict[int, float] = {}  # the plate's share of the top face, per brick
        # The EGL renderer's default texture in its GL context, looked for after its first
        # image (None: not yet; brickfit.sim.egl; RgbdCamera sets its mipmap levels).
        self.egl_default_textures: Optional[list[int]] = None

    def add_brick(
        self,
        brick: _core.Brick,
        T_world_brick: npt.ArrayLike,
        rgba: Optional[tuple[float, float, float, float]] = None,
        plate: float = 0.0,
    ) -> int:
        """Adds a box of the brick's size and mass; returns its body id.

        ``plate`` > 0 adds the white ferromagnetic plate on the top face, covering that share
        of the face's length and width (0 = no plate, as in the thesis's detection tests).
        """
        if not isinstance(brick, _core.Brick):
            raise TypeError(f"brick: expected a brickfit.Brick, got {type(brick).__name__}")
        T_world_brick = as_transform(T_world_brick, "T_world_brick")
        if not 0.0 <= plate <= 1.0:
            raise ValueError(f"plate: expected a share of the top face in [0, 1], got {plate}")
        if rgba is not None and (len(rgba) != 4 or not all(0.0 <= c <= 1.0 for c in rgba)):
            raise ValueError(f"rgba: expected 4 values in [0, 1], got {rgba!r}")
        half = [brick.length / 2, brick.width / 2, brick.height / 2]
        colour = rgba if rgba is not None else BRICK_RGBA.get(brick.name, BRICK_RGBA["red"])
        col = pybullet.createCollisionShape(pybullet.GEOM_BOX, halfExtents=half, physicsClientId=self.client)
        if plate > 0.0:
            plate_half = [half[0] * plate, half[1] * plate, PLATE_THICKNESS / 2]
            vis = pybullet.createVisualShapeArray(
                shapeTypes=[pybullet.GEOM_BOX, pybullet.GEOM_BOX],
                halfExtents=[half, plate_half],
                rgbaColors=[colour, PLATE_RGBA],
                visualFramePositions=[[0, 0, 0], [0, 0, half[2] + PLATE_THICKNESS / 2]],
                physicsClientId=self.client)
        else:
            vis = pybullet.createVisualShape(pybullet.GEOM_BOX, halfExtents=half, rgbaColor=colour,
                                             physicsClientId=self.client)
        position, orientation = pybullet_from_transform(T_world_brick)
        body = pybullet.createMultiBody(brick.mass, col, vis, position, orientation,
                                        physicsClientId=self.client)
        self.bricks[body] = brick
        self.plates[body] = plate
        return body

    def cut_ground(self, T_world_frame: npt.ArrayLike, holes: list[tuple[float, float, float, float]]) -> int:
        """Leaves the ground's top out of the drawn image under ``holes``, rectangles (x_min,
        x_max, y_min, y_max; m) in the frame ``T_world_frame`` (a pose on the ground), where a
        thin body lies flat on it (the wall's 3 mm base): pybullet's EGL renderer (Mesa's
        software OpenGL) z-fights a surface 3 mm over the ground's 50 m box from about a metre
        away, the body coming out in stripes of its colour and the ground's (16-25 % of a base's
        pixels lost from 1-3 m; drawn by the software renderer, or over a ground with the hole,
        within 1 %; docs/wall.md). Only what is drawn changes: the ground's collision box
        stays as it was, and what a hole leaves open is what covers it. The drawn ground is
        then the 50 m square around the world's origin turned to the frame, in pieces around
        the holes (one per run of grid cells outside every hole, at most MAX_GROUND_TILES).
        Holes given again (in the same frame) are added to those before. Returns the ground's
        new body id (``ground``; pybullet may give it the old one's)."""
        T = as_transform(T_world_frame, "T_world_frame")
        if abs(T[2, 2] - 1.0) > 1e-6 or abs(T[2, 3]) > 1e-6:
            raise ValueError("T_world_frame: expected a pose on the ground (z up, origin at z = 0), "
                             f"got z axis {T[:3, 2].round(3).tolist()} at height {T[2, 3]:.3f} m")
        if self.T_world_holes is not None and not np.allclose(T, self.T_world_holes, atol=1e-9):
            raise ValueError("T_world_frame: expected the frame of the holes cut before (one frame per scene), "
                             f"got another one at {T[:2, 3].round(3).tolist()}")
        rects = []
        for k, h in enumerate(holes):
            if len(h) != 4 or not all(np.isfinite(v) for v in h) or not (h[0] < h[1] and h[2] < h[3]):
                raise ValueError(f"holes[{k}]: expected (x_min, x_max, y_min, y_max) with min < max, got {h!r}")
            rects.append(tuple(float(v) for v in h))
        all_holes = self.ground_holes + rects  # type: ignore[operator]
        # the square's corners in the frame, and a grid through every hole's sides
        centre = np.linalg.inv(T) @ np.array([0.0, 0.0, 0.0, 1.0])
        r = GROUND_HALF[0]
        xs = sorted({centre[0] - r, centre[0] + r, *[min(max(v, centre[0] - r), centre[0] + r)
                                                     for h in all_holes for v in h[:2]]})
        ys = sorted({centre[1] - r, centre[1] + r, *[min(max(v, centre[1] - r), centre[1] + r)
                                                     for h in all_holes for v in h[2:]]})
        # per row of the grid, the runs of cells outside every hole, one tile each
        tiles = []
        for y0, y1 in zip(ys[:-1], ys[1:]):
            run: Optional[list[float]] = None
            for x0, x1 in zip(xs[:-1], xs[1:]):
                cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
                hole = any(a < cx < b and c < cy < d for a, b, c, d in all_holes)
                if not hole and run is not None:
                    run[1] = x1
                elif not hole:
                    run = [x0, x1]
                if hole and run is not None:
                    tiles.append((*run, y0, y1))
                    run = None
            if run is not None:
                tiles.append((*run, y0, y1))
        if len(tiles) > MAX_GROUND_TILES:
            raise ValueError(f"holes: expected holes the ground can be drawn around in at most {MAX_GROUND_TILES} "
                             f"pieces (pybullet's limit for one body's shapes), got {len(tiles)} pieces")
        _, orientation = pybullet_from_transform(T)
        halves = [[(x1 - x0) / 2, (y1 - y0) / 2, GROUND_HALF[2]] for x0, x1, y0, y1 in tiles]
        # in the ground body's frame (world axes, its origin GROUND_HALF[2] below z = 0)
        positions = [(T @ np.array([(x0 + x1) / 2, (y0 + y1) / 2, 0.0, 1.0]))[:3].tolist() for x0, x1, y0, y1 in tiles]
        vis = pybullet.createVisualShapeArray(
            shapeTypes=[pybullet.GEOM_BOX] * len(tiles), halfExtents=halves, rgbaColors=[GROUND_RGBA] * len(tiles),
            visualFramePositions=positions, visualFrameOrientations=[orientation] * len(tiles),
            physicsClientId=self.client)
        if vis < 0:
            raise RuntimeError(f"cut_ground: pybullet could not make the ground's {len(tiles)} pieces")
        self.ground_holes, self.T_world_holes = all_holes, T
        pybullet.removeBody(self.ground, physicsClientId=self.client)
        self.ground = pybullet.createMultiBody(0.0, self._ground_col, vis, [0, 0, -GROUND_HALF[2]],
                                               physicsClientId=self.client)
        return self.ground

    def plate_outline(self, body: int) -> Optional[tuple[float, float]]:
        """Half the plate's length and width (m, brick frame, on its +z face), or None
        when the brick has no plate."""
        share = self.plates[body]
        brick = self.bricks[body]
        return None if share <= 0.0 else (share * brick.length / 2, share * brick.width / 2)

    def T_world_brick(self, body: int) -> npt.NDArray[np.float64]:
        position, orientation = pybullet.getBasePositionAndOrientation(body, physicsClientId=self.client)
        return transform_from_pybullet(position, orientation)

    def close(self) -> None:
        if self.owns_client and pybullet.isConnected(self.client):
            with quiet_native_output(self.quiet and self.egl):
                pybullet.disconnect(self.client)

    def __enter__(self) -> "BrickScene":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
