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
        """Returns a noisy copy of ``depth`` (metres, 0 = no data)."""
        z = depth.astype(np.float64)
        valid = np.isfinite(z) & (z > 0)
        h, w = z.shape
        theta = incidence_angle(np.where(valid, z, 0.0), fx, fy, cx, cy)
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


def incidence_angle(
    depth: npt.NDArray[np.float64], fx: float, fy: float, cx: float, cy: float
) -> npt.NDArray[np.float64]:
    """Angle (rad) between each pixel's ray and the surface normal from depth gradients."""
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
