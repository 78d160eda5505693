"""Shared fixtures: the thesis's detection frames and approach sequence, rendered once."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pytest

import brickfit
from brickfit.sim.protocols import THESIS_YAWS_DEG, approach_sequence, detection_sequence

STATIC_FRAMES = 5  # frames per yaw for the multi-shot (kf) run


@dataclass
class Rendered:
    frames: list            # brickfit.sim.Frame
    truths: list            # T_camera_brick per frame


def _render(seq) -> Rendered:
    frames = list(seq)
    truths = [seq.truth(f) for f in frames]
    seq.close()
    return Rendered(frames, truths)


@pytest.fixture(scope="session")
def red() -> brickfit.Brick:
    return brickfit.Brick.mbzirc("red")


@pytest.fixture(scope="session")
def camera() -> brickfit.CameraIntrinsics:
    return brickfit.CameraIntrinsics()


@pytest.fixture(scope="session")
def thesis_frames() -> dict[float, Rendered]:
    """The thesis's detection test (Fig. 12): red brick 1 m from a camera 0.70 m high,
    25 yaws from -90 to 90 degrees, Kinect-like noise on (seeded per yaw)."""
    return {float(yaw): _render(detection_sequence(np.radians(yaw), frames=STATIC_FRAMES, seed=100 + i))
            for i, yaw in enumerate(THESIS_YAWS_DEG)}


@pytest.fixture(scope="session")
def approach() -> Rendered:
    """The approach test (Figs. 13-14): from 2.0 m to 0.6 m at 0.5 m/s, 30 frames/s."""
    return _render(approach_sequence(seed=7))


@pytest.fixture(scope="session")
def one_frame(thesis_frames):
    """A single noisy frame of the brick at yaw 30 degrees, with its truth."""
    r = thesis_frames[30.0]
    return r.frames[0], r.truths[0]
