"""brickfit: fast 6-DoF tracking of bricks in RGB-D frames.

The pipeline of the thesis *Vision-based detection and grasping by a mobile manipulator* (sec. 3): HSV segmentation of the brick's colour
(largest connected component), its surface points from the aligned depth image, a brick
model generated from the predicted pose (face selection and sampling, eq. 1-2), PCL's
point-to-point ICP, and a 12-state constant-velocity Kalman filter (eq. 3-6) with outlier
gating and re-initialisation (eq. 7-11). The C++ core does the work; this package is a thin,
typed layer over it.

Frames and units: see ``docs/frames.md``. Everything is SI (metres, radians, seconds).
``T_a_b`` maps coordinates in frame ``b`` into frame ``a``.

Example::

    import brickfit
    cam = brickfit.CameraIntrinsics(fx=525.0, fy=525.0, cx=319.5, cy=239.5, width=640, height=480)
    tracker = brickfit.Tracker(cam, brickfit.Brick.mbzirc("red"), mode="kf")
    est = tracker.update(rgb, depth)          # uint8 (H, W, 3) RGB, float32 (H, W) metres
    if est.valid:
        T_camera_brick = est.pose             # (4, 4) float64

Every brick of every colour at once, with identities (docs/multi_tracking.md)::

    mt = brickfit.MultiTracker(cam)           # the four MBZIRC colours
    for tr in mt.update(rgb, depth, T_world_camera=T, stamp=t):
        tr.id, tr.colour, tr.valid, tr.status, tr.T_world_brick, tr.covariance
"""

from __future__ import annotations

from brickfit._core import (
    COLOURS,
    Brick,
    CameraIntrinsics,
    ColourComponent,
    ColourLabeller,
    Estimate,
    HsvRange,
    IcpConfig,
    IcpResult,
    KalmanConfig,
    KalmanFilter,
    ModelConfig,
    RefineConfig,
    RefineResult,
    SegmentationResult,
    Segmenter,
    TrackerConfig,
    __version__,
)
from brickfit.geometry import (
    centre_error,
    default_T_world_camera,
    long_axis_error,
    pose_to_transform,
    transform_to_pose,
)
from brickfit.pipeline import generate_model, icp, icp_to_brick, initial_pose, initial_yaw, refine_pose, segment
from brickfit.multi import MultiConfig, MultiTracker, Track
from brickfit.tracking import MODES, Tracker

__all__ = [
    "COLOURS",
    "MODES",
    "Brick",
    "CameraIntrinsics",
    "ColourComponent",
    "ColourLabeller",
    "Estimate",
    "HsvRange",
    "IcpConfig",
    "IcpResult",
    "KalmanConfig",
    "KalmanFilter",
    "ModelConfig",
    "MultiConfig",
    "MultiTracker",
    "RefineConfig",
    "RefineResult",
    "SegmentationResult",
    "Segmenter",
    "Tracker",
    "Track",
    "TrackerConfig",
    "__version__",
    "centre_error",
    "default_T_world_camera",
    "generate_model",
    "icp",
    "icp_to_brick",
    "initial_pose",
    "initial_yaw",
    "long_axis_error",
    "pose_to_transform",
    "refine_pose",
    "segment",
    "transform_to_pose",
]
