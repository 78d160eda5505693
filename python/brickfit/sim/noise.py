"""A Kinect v1-like depth noise model (docs/bricks_and_sensor.md; Nguyen, Izadi, Lovell 2012).

- axial: sigma_z(z, theta) = 0.0012 + 0.0019 (z - 0.4)^2
                             + (0.0001 / sqrt(z)) theta^2 / (pi/2 - theta)^2   [metres]
- lateral: sigma_L(theta) = 0.8 + 0.035 theta / (pi/2 - theta)   [pixels]
- disparity quantised to 1/8 px with a 7.5 cm baseline;
- no data (0) outside [min_range, max_range] and at grazing angles beyond max_incidence.

theta is the angle between the pixel's ray and the surface normal, estimated from the
noise-free depth image.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from brickfit import _core


@dataclass(frozen=True)
class KinectNoise:
    baseline: float = 0.075          # m
    disparity_step: float = 0.125    # px (1/8)
    min_range: float = 0.5           # m
    max_range: float = 4.5           # m
    max_incidence: float = np.radians(84.0)  # rad: steeper surfaces return no data
    axial: bool = True
    lateral: bool = True
    quantise: bool = True

    def __post_init__(self) -> None:
        for name in ("baseline", "disparity_step", "min_range", "max_range", "max_incidence"):
            value = getattr(self, name)
            if not isinstance(value, (int, float)) or not 0.0 < value < np.inf:
                raise ValueError(f"{name}: expected a positive finite number, got {value!r}")
        if not self.min_range < self.max_range:
            raise ValueError(f"min_range, max_range: expected min_range < max_range, got {self.min_range}, "
                             f"{self.max_range}")
        if not self.max_incidence <= np.pi / 2:
            raise ValueError(f"max_incidence: expected at most pi/2 rad, got {self.max_incidence}")

    def apply(
        self,
        depth: npt.NDArray[np.float32],
        fx: float,
        fy: float,
        cx: float,
        cy: float,
        rng: np.random.Generator,
    ) -> npt.NDArray[np.float32]:
        """Returns a noisy copy of ``depth`` (metres, 0 = no data).

        The random draws are (H, W) standard normal images from ``rng``, in this order: the
        lateral shift along u, along v (when ``lateral``), the axial noise (when ``axial``).
        The arithmetic is the C++ core's (``brickfit::apply_depth_noise``, one pass over the
        pixels): the formulas above in float64, one operation after another as they read;
        tests/test_noise.py checks the result against the formulas applied to whole images
        with numpy."""
        z = np.ascontiguousarray(depth, dtype=np.float64)
        if z.ndim != 2:
            raise ValueError(f"depth: expected an (H, W) image, got an array of shape {z.shape}")
        h, w = z.shape
        shift_u = rng.standard_normal((h, w)) if self.lateral else None
        shift_v = rng.standard_normal((h, w)) if self.lateral else None
        axial = rng.standard_normal((h, w)) if self.axial else None
        return _core.apply_depth_noise(z, float(fx), float(fy), float(cx), float(cy), shift_u, shift_v, axial,
                                       float(self.baseline), float(self.disparity_step), float(self.min_range),
                                       float(self.max_range), float(self.max_incidence), self.lateral, self.axial,
                                       self.quantise)


def incidence_angle(
    depth: npt.NDArray[np.float64], fx: float, fy: float, cx: float, cy: float
) -> npt.NDArray[np.float64]:
    """Angle (rad) between each pixel's ray and the surface normal from depth gradients.

    The points P = z (u, v, 1); their central differences along the image's columns (du)
    and rows (dv), one-sided at the borders (``numpy.gradient``); the normal n = du x dv;
    theta = arccos(|n . ray| / max(|n| |ray|, 1e-12)), 0 where |n| = 0 (C++:
    ``brickfit::incidence_angle``; tests/test_noise.py compares it with the same written
    with numpy on stacked (H, W, 3) points). ``depth``: (H, W), at least 2 x 2, metres, 0 = none."""
    return _core.incidence_angle(np.ascontiguousarray(depth, dtype=np.float64), float(fx), float(fy), float(cx),
                                 float(cy))
