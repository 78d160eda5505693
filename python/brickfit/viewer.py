"""A live 3D view with rerun (``rerun-sdk``, the ``.[rerun]`` extra): what the tracker saw and
what it made of it, frame by frame, in a viewer or an ``.rrd`` file to open later
(``rerun FILE.rrd``).

Entities, in the ``world`` frame (z up; for a recording, the camera's mount; for the simulator,
its world):

- ``world/camera``: the camera's pose and pinhole (OpenCV's optical frame: x right, y down, z
  forward), with ``rgb`` (the colour image), ``mask`` (the segmented pixels, when given) and
  ``depth`` (metres; the viewer shows it as points in 3D too);
- ``world/points``: the points the fit used (the single tracker's segmented points);
- ``world/bricks/<name>``: each fitted brick as a box at its pose (``world/truth/<name>``: the
  true box, in the simulator);
- ``world/robot``: the base and the arm's links, in a grasp trial;
- ``plots/...``: scalars over time (errors against the truth, distance, rates);
- ``net/stage``: the Petri net's stage, as text, when it changes.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Iterable, Optional, Sequence

import numpy as np
import numpy.typing as npt

from brickfit import _core
from brickfit.geometry import transform_points

RERUN_MISSING = "the rerun view needs rerun-sdk, an optional extra: pip install 'brickfit[rerun]'"
BOX_RGB = {"red": (230, 60, 60), "green": (60, 200, 60), "blue": (70, 110, 240), "orange": (250, 160, 40)}


def _rerun() -> Any:
    try:
        import rerun
    except ImportError as e:
        raise ImportError(RERUN_MISSING) from e
    return rerun


class RerunView:
    """One rerun recording: ``spawn`` a viewer, and/or ``save`` to an ``.rrd`` file (one of them
    is needed). Call :meth:`set_time` for each frame, then log what it has; :meth:`close` at the
    end (or use it as a context manager)."""

    jpeg_quality = 90  # the colour images are stored as JPEG

    def __init__(self, application: str = "brickfit", spawn: bool = False, save: Optional[str | Path] = None) -> None:
        if not spawn and save is None:
            raise ValueError("RerunView: expected spawn=True or a save path, got neither")
        rr = _rerun()
        self.rr = rr
        self.rec = rr.RecordingStream(application)
        if save is not None:
            Path(save).parent.mkdir(parents=True, exist_ok=True)
        if spawn:
            self.rec.spawn(connect=save is None)  # starts the viewer (the `rerun` command of the extra)
            if save is not None:  # both: to the viewer and to the file
                self.rec.set_sinks(rr.GrpcSink(), rr.FileSink(str(save)))
        elif save is not None:
            self.rec.save(str(save))
        self.rec.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
        self._stage: Optional[str] = None

    def set_time(self, seconds: float, frame: Optional[int] = None) -> None:
        self.rec.set_time("time", duration=float(seconds))
        if frame is not None:
            self.rec.set_time("frame", sequence=int(frame))

    def _transform(self, path: str, T: npt.ArrayLike) -> None:
        T = np.asarray(T, dtype=np.float64)
        self.rec.log(path, self.rr.Transform3D(translation=T[:3, 3], mat3x3=T[:3, :3]))

    def camera(self, camera: _core.CameraIntrinsics, T_world_camera: npt.ArrayLike, rgb: npt.NDArray[np.uint8],
               depth: Optional[npt.NDArray[np.float32]] = None, mask: Optional[npt.NDArray[np.bool_]] = None,
               path: str = "world/camera") -> None:
        """The camera at its pose with this frame's images."""
        rr = self.rr
        self._transform(path, T_world_camera)
        K = np.array([[camera.fx, 0, camera.cx], [0, camera.fy, camera.cy], [0, 0, 1]])
        self.rec.log(path, rr.Pinhole(image_from_camera=K, resolution=[camera.width, camera.height],
                                      camera_xyz=rr.ViewCoordinates.RDF, image_plane_distance=0.3))
        self.rec.log(f"{path}/rgb", rr.Image(rgb).compress(jpeg_quality=self.jpeg_quality))
        if depth is not None:  # millimetres in 16 bits: half the float's bytes, finer than the sensor
            mm = np.round(np.nan_to_num(depth, nan=0.0, posinf=0.0, neginf=0.0) * 1000.0).clip(0, 65535)
            self.rec.log(f"{path}/depth", rr.DepthImage(mm.astype(np.uint16), meter=1000.0))
        if mask is not None:  # bool (one class) or uint8 class ids (0 none)
            self.rec.log(f"{path}/mask", rr.SegmentationImage(np.asarray(mask, dtype=np.uint8)))

    def clear(self, path: str) -> None:
        """Nothing at ``path`` from this frame on (until logged again)."""
        self.rec.log(path, self.rr.Clear(recursive=False))

    def points(self, points: npt.ArrayLike, T_world_frame: npt.ArrayLike, path: str = "world/points",
               colour=(255, 230, 0)) -> None:
        """Points (N, 3) given in a frame whose pose in the world is ``T_world_frame`` (e.g. the
        camera's), shown in the world."""
        p = transform_points(T_world_frame, points).astype(np.float32)
        self.rec.log(path, self.rr.Points3D(p, colors=[colour], radii=0.004))

    def brick(self, name: str, brick: _core.Brick, T_world_brick: Optional[npt.ArrayLike], label: str = "",
              path: str = "world/bricks", colour: Optional[Sequence[int]] = None, valid: bool = True) -> None:
        """A brick as a box at ``T_world_brick`` (None: cleared this frame)."""
        entity = f"{path}/{name}"
        if T_world_brick is None:
            self.rec.log(entity, self.rr.Clear(recursive=False))
            return
        self._transform(entity, T_world_brick)
        rgb = tuple(colour) if colour is not None else BOX_RGB.get(brick.name, (255, 255, 255))
        self.rec.log(entity, self.rr.Boxes3D(half_sizes=[[brick.length / 2, brick.width / 2, brick.height / 2]],
                                             colors=[rgb], labels=[label] if label else None,
                                             radii=0.006 if valid else 0.002))

    def tracks(self, tracks: Iterable[Any], bricks: dict[str, _core.Brick], T_world_camera: npt.ArrayLike) -> None:
        """brickfit.Track objects (a frame of MultiTracker or of ``brickfit track``) as boxes;
        those of the last frame that are gone are cleared."""
        T_wc = np.asarray(T_world_camera, dtype=np.float64)
        seen = set()
        for tr in tracks:
            name = f"{tr.id}_{tr.colour}"
            seen.add(name)
            self.brick(name, bricks[tr.colour], T_wc @ np.asarray(tr.pose), f"{tr.id} {tr.status}", valid=bool(tr.valid))
        for name in getattr(self, "_tracks_shown", set()) - seen:
            self.brick(name, bricks[name.split("_", 1)[1]], None)
        self._tracks_shown = seen

    def links(self, positions_world: npt.ArrayLike, path: str = "world/robot/arm") -> None:
        """A chain of points (the arm's joints, base to magnet) as a line strip."""
        p = np.asarray(positions_world, dtype=np.float32).reshape(-1, 3)
        self.rec.log(path, self.rr.LineStrips3D([p], colors=[(90, 90, 110)], radii=0.02))

    def box(self, path: str, T_world: npt.ArrayLike, size: Sequence[float], colour: Sequence[int]) -> None:
        self._transform(path, T_world)
        self.rec.log(path, self.rr.Boxes3D(half_sizes=[[s / 2 for s in size]], colors=[tuple(colour)], radii=0.004))

    def scalar(self, name: str, value: Optional[float]) -> None:
        """``plots/<name>``: a value over time (None or NaN: nothing this frame)."""
        if value is not None and np.isfinite(value):
            self.rec.log(f"plots/{name}", self.rr.Scalars(float(value)))

    def stage(self, stage: str) -> None:
        """``net/stage``: the Petri net's stage, logged when it changes."""
        if stage != self._stage:
            self.rec.log("net/stage", self.rr.TextLog(stage, level="INFO"))
            self._stage = stage

    def close(self) -> None:
        self.rec.flush()
        self.rec.disconnect()

    def __enter__(self) -> "RerunView":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def open_view(application: str, spawn: bool, save: Optional[str]) -> Optional[RerunView]:
    """A RerunView when either is asked for, else None."""
    return RerunView(application, spawn, save) if (spawn or save) else None
