"""The tracker: the whole pipeline frame by frame (thesis Fig. 7 and 9)."""

from __future__ import annotations

from typing import Literal, Optional

import numpy as np
import numpy.typing as npt

from brickfit import _core

Mode = Literal["single", "init", "kf"]
MODES: tuple[str, ...] = tuple(_core.MODES)  # the core's list


class Tracker:
    """Tracks one brick's pose ``T_camera_brick`` in a stream of aligned RGB-D frames.

    Modes (the three methods of the thesis's Fig. 12):

    - ``"single"``: ICP from a fixed guess every frame (the single-shot baseline). The guess
      is ``config.single_guess`` when set, else the brick lying flat with yaw 0 at the mean of
      its points.
    - ``"init"``: the initialisation module (mean + SVD yaw, eq. 7-11) then ICP, every frame.
    - ``"kf"``: multi-shot. The Kalman filter predicts the pose, the model is generated for
      the predicted pose, the segmentation searches only the predicted region, ICP starts
      from the prediction and its result updates the filter. The first frame, a frame after
      an invalid one, and a frame whose ICP pose fails the matching step re-initialise
      (from the whole frame).

    Beyond the thesis, by default, every registration is refined against the exact box and
    the colour silhouette's outline (``config.refine``; docs/weak_axis.md), which fixes the
    directions depth alone leaves weak (the brick's length seen broadside), and reports the
    pose's covariance (``est.pose_covariance``). ``config.refine.enabled = False`` gives
    the thesis's registration alone.

    Colour: the brick's HSV window, but a pixel's value need only clear a noise floor
    (``config.value_floor``, 20) instead of the window's minimum (50 for the MBZIRC bricks),
    so a brick in shadow or under-exposed is still found (docs/faults.md);
    ``config.thesis_thresholds = True`` uses the window as it is.

    A frame with no brick, too few valid depth points or a rejected fit gives an estimate
    with ``valid == False`` (and ``status`` saying why); it never raises for that. Wrong
    argument shapes, dtypes or sizes raise ``ValueError`` naming the argument.

    Threads: the C++ work runs without the GIL, so trackers in separate threads run in
    parallel (bench/thread_scaling.py) and give bit-identical results to running them one
    after another (tests/test_threads.py). One tracker shared by threads is safe: each of its
    methods takes the tracker's own lock (waiting for it with the GIL released), so calls are
    serialised, never interleaved; but frames from two threads then arrive in whatever order
    the threads run, so give each camera stream its own tracker. The arguments (arrays,
    configs) must not be modified by another thread while a call runs.
    """

    def __init__(
        self,
        camera: _core.CameraIntrinsics,
        brick: _core.Brick,
        mode: Mode = "kf",
        config: Optional[_core.TrackerConfig] = None,
    ) -> None:
        if mode not in MODES:
            raise ValueError(f"mode: expected one of {MODES}, got {mode!r}")
        cfg = config if config is not None else _core.TrackerConfig()
        cfg.mode = mode
        self._raw = _core.Tracker(camera, brick, cfg)

    def update(
        self,
        rgb: npt.NDArray[np.uint8],
        depth: npt.NDArray[np.float32],
        T_world_camera: Optional[npt.ArrayLike] = None,
        stamp: Optional[float] = None,
    ) -> _core.Estimate:
        """Processes one frame.

        Args:
            rgb: uint8 array (H, W, 3), RGB order, of the intrinsics' size.
            depth: float32 array (H, W) in metres, aligned with ``rgb``; 0 or NaN = no data.
            T_world_camera: optional (4, 4) pose of the camera in a world frame whose z axis
                points up (odometry will do). Its rotation replaces the default camera
                attitude (pitched down pi/4, no roll) in the ground-plane assumptions of the
                initialisation, and in ``kf`` mode the filter then runs in the world frame
                (``config.world_frame_filter``), where the brick is static while the camera
                sways and turns; ``est.pose_world`` is the estimate there.
            stamp: optional time of the frame in seconds; the filter predicts over the
                interval since the last stamped frame (else ``config.frame_interval``).
        """
        return self._raw.update(rgb, depth, T_world_camera, stamp)

    def reset(self) -> None:
        """Forgets the track: the next frame re-initialises."""
        self._raw.reset()

    def thesis_rms(self, depth: npt.NDArray[np.float32]) -> float:
        """The thesis's eq. (12) in its own direction for the last valid fit, in metres.

        Over every point of the brick model generated at the fitted pose, the distance to
        its closest segmented point, all the (eroded) component's pixels back-projected from
        ``depth`` (pass the last frame's), with no distance cut; NaN without a fit.
        ``est.rms`` runs the other way (the sub-sampled points to the model, within the
        correspondence distance). Computed on demand (a few milliseconds), not by
        :meth:`update`.
        """
        return float(self._raw.thesis_rms(depth))

    def mask(self) -> npt.NDArray[np.bool_]:
        """The last frame's brick pixels, (H, W) bool."""
        return self._raw.mask()

    def scene_points(self) -> npt.NDArray[np.float32]:
        """The last frame's segmented points fed to ICP, (N, 3) in the camera frame."""
        return self._raw.scene_points()

    def model_points(self) -> npt.NDArray[np.float32]:
        """The last model generated, (M, 3) in the brick frame."""
        return self._raw.model_points()

    @property
    def camera(self) -> _core.CameraIntrinsics:
        return self._raw.camera

    @property
    def brick(self) -> _core.Brick:
        return self._raw.brick

    @property
    def config(self) -> _core.TrackerConfig:
        """A copy of the configuration in use."""
        return self._raw.config

    @property
    def mode(self) -> str:
        return self._raw.config.mode
