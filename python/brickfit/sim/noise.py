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

import functools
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
        """Returns a noisy copy of ``depth`` (metres, 0 = no data).

        The random draws are (H, W) standard normal images, in this order: the lateral shift
        along u, along v (when ``lateral``), the axial noise (when ``axial``). The arithmetic
        is the formulas above in float64, one operation after another as they read, applied
        to blocks of rows in place (fewer temporaries, in cache): tests/test_noise.py checks
        the result bit for bit against the formulas applied to whole images."""
        z = depth.astype(np.float64)
        valid = np.isfinite(z) & (z > 0)
        h, w = z.shape
        theta = incidence_angle(np.where(valid, z, 0.0), fx, fy, cx, cy)
        np.clip(theta, 0.0, np.pi / 2 - 1e-3, out=theta)
        shift_u = rng.standard_normal((h, w)) if self.lateral else None
        shift_v = rng.standard_normal((h, w)) if self.lateral else None
        axial = rng.standard_normal((h, w)) if self.axial else None
        result = np.empty((h, w), np.float32)
        fb = fx * self.baseline
        columns = np.arange(w)[None, :]
        for r0 in range(0, h, _BLOCK_ROWS):
            r1 = min(r0 + _BLOCK_ROWS, h)
            out, ok, th = z[r0:r1], valid[r0:r1], theta[r0:r1]
            if self.lateral:
                # sigma_l = 0.8 + 0.035 theta / (pi/2 - theta); the pixel takes the (rounded,
                # clipped) shifted pixel's depth, validity and angle
                sigma_l = np.multiply(0.035, th)
                tmp = np.subtract(np.pi / 2, th)
                np.divide(sigma_l, tmp, out=sigma_l)
                np.add(0.8, sigma_l, out=sigma_l)
                np.multiply(shift_u[r0:r1], sigma_l, out=tmp)  # type: ignore[index]
                uu = np.rint(tmp, out=tmp).astype(np.int64)
                np.multiply(shift_v[r0:r1], sigma_l, out=tmp)  # type: ignore[index]
                vv = np.rint(tmp, out=tmp).astype(np.int64)
                uu += columns
                np.maximum(uu, 0, out=uu)  # clipped to the image (integers: = numpy.clip)
                np.minimum(uu, w - 1, out=uu)
                vv += np.arange(r0, r1)[:, None]
                np.maximum(vv, 0, out=vv)
                np.minimum(vv, h - 1, out=vv)
                source = np.multiply(vv, w, out=vv)
                source += uu  # the flat index of (vv, uu)
                out, th = np.take(z, source), np.take(theta, source)
                ok = np.isfinite(out)  # = valid at the source: a function of its depth
                ok &= out > 0
            if self.axial:
                # sigma_z = 0.0012 + 0.0019 (z - 0.4)^2 + (0.0001 / sqrt(z)) theta^2 / (pi/2 - theta)^2
                zc = np.where(ok, out, 1.0)
                sigma_z = np.subtract(zc, 0.4)
                np.square(sigma_z, out=sigma_z)
                np.multiply(0.0019, sigma_z, out=sigma_z)
                np.add(0.0012, sigma_z, out=sigma_z)
                np.sqrt(zc, out=zc)
                np.divide(0.0001, zc, out=zc)
                tmp = np.square(th)
                np.multiply(zc, tmp, out=zc)
                np.subtract(np.pi / 2, th, out=tmp)
                np.square(tmp, out=tmp)
                np.divide(zc, tmp, out=zc)
                np.add(sigma_z, zc, out=sigma_z)
                np.multiply(axial[r0:r1], sigma_z, out=sigma_z)  # type: ignore[index]
                out = np.add(out, sigma_z, out=sigma_z)
            if self.quantise:
                # disparity = f b / z, rounded to the step (at least one step); z = f b / disparity
                positive = out > 0
                positive &= ok
                disparity = np.where(positive, out, 1.0)
                np.divide(fb, disparity, out=disparity)
                np.divide(disparity, self.disparity_step, out=disparity)
                np.round(disparity, out=disparity)
                np.maximum(disparity, 1.0, out=disparity)
                np.multiply(disparity, self.disparity_step, out=disparity)
                out = np.divide(fb, disparity, out=disparity)
            keep = out >= self.min_range
            keep &= ok
            keep &= out <= self.max_range
            keep &= th <= self.max_incidence
            result[r0:r1] = np.where(keep, out, 0.0)
        return result


_BLOCK_ROWS = 32  # image rows per block: a block's float64 temporaries stay in the core's cache


@functools.lru_cache(maxsize=8)
def _rays(h: int, w: int, fx: float, fy: float, cx: float, cy: float
          ) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """Each pixel's ray (u, v, 1) on the z = 1 plane: u per column (1, W), v per row (H, 1),
    and the ray's length (H, W), read-only. The same for every frame of a camera: kept."""
    u = ((np.arange(w) - cx) / fx)[None, :]
    v = ((np.arange(h) - cy) / fy)[:, None]
    length = np.sqrt(np.square(u) + np.square(v) + 1.0)  # (u^2 + v^2) + 1, as numpy's norm sums
    for a in (u, v, length):
        a.setflags(write=False)
    return u, v, length


def _column_gradient(f: npt.NDArray[np.float64], out: npt.NDArray[np.float64]) -> None:
    """``numpy.gradient(f, axis=1)`` of a C-contiguous block of rows into ``out`` (also
    C-contiguous): (f[:, j+1] - f[:, j-1]) / 2 inside, one-sided differences at the first and
    last columns. The inside is computed along the flattened rows (one contiguous run; the
    values that straddle two rows land on the border columns, overwritten after)."""
    flat, dst = f.reshape(-1), out.reshape(-1)
    inner = dst[1:-1]
    np.subtract(flat[2:], flat[:-2], out=inner)
    np.multiply(inner, 0.5, out=inner)  # = / 2 exactly
    np.subtract(f[:, 1], f[:, 0], out=out[:, 0])
    np.subtract(f[:, -1], f[:, -2], out=out[:, -1])


def _row_gradient(f: npt.NDArray[np.float64], r0: int, r1: int, out: npt.NDArray[np.float64]) -> None:
    """Rows r0 .. r1 - 1 of ``numpy.gradient(f, axis=0)`` into ``out`` (r1 - r0 rows)."""
    h = f.shape[0]
    i0, i1 = max(r0, 1), min(r1, h - 1)
    if i1 > i0:
        inner = out[i0 - r0:i1 - r0]
        np.subtract(f[i0 + 1:i1 + 1], f[i0 - 1:i1 - 1], out=inner)
        np.multiply(inner, 0.5, out=inner)  # = / 2 exactly
    if r0 == 0:
        np.subtract(f[1], f[0], out=out[0])
    if r1 == h:
        np.subtract(f[h - 1], f[h - 2], out=out[h - 1 - r0])


def incidence_angle(
    depth: npt.NDArray[np.float64], fx: float, fy: float, cx: float, cy: float
) -> npt.NDArray[np.float64]:
    """Angle (rad) between each pixel's ray and the surface normal from depth gradients.

    The points P = z (u, v, 1); their central differences along the image's columns (du)
    and rows (dv), one-sided at the borders (``numpy.gradient``); the normal n = du x dv;
    theta = arccos(|n . ray| / max(|n| |ray|, 1e-12)), 0 where |n| = 0. Computed per
    coordinate and per block of rows, with the operations and their order of the same on
    stacked (H, W, 3) points (``numpy.cross``, ``numpy.linalg.norm``): tests/test_noise.py
    compares the two bit for bit."""
    z = np.ascontiguousarray(depth, dtype=np.float64)
    h, w = z.shape
    u, v, ray_norm = _rays(h, w, float(fx), float(fy), float(cx), float(cy))
    X = z * u
    Y = z * v
    theta = np.empty((h, w))
    buffers = np.empty((10, min(_BLOCK_ROWS, h), w))
    for r0 in range(0, h, _BLOCK_ROWS):
        r1 = min(r0 + _BLOCK_ROWS, h)
        dux, duy, duz, dvx, dvy, dvz, n0, n1, n2, tmp = (b[:r1 - r0] for b in buffers)
        _column_gradient(X[r0:r1], dux)
        _column_gradient(Y[r0:r1], duy)
        _column_gradient(z[r0:r1], duz)
        _row_gradient(X, r0, r1, dvx)
        _row_gradient(Y, r0, r1, dvy)
        _row_gradient(z, r0, r1, dvz)
        # n = du x dv, as numpy.cross: n0 = a1 b2 - a2 b1, n1 = a2 b0 - a0 b2, n2 = a0 b1 - a1 b0
        np.multiply(duy, dvz, out=n0)
        n0 -= np.multiply(duz, dvy, out=tmp)
        np.multiply(duz, dvx, out=n1)
        n1 -= np.multiply(dux, dvz, out=tmp)
        np.multiply(dux, dvy, out=n2)
        n2 -= np.multiply(duy, dvx, out=tmp)
        n_norm = np.square(n0, out=dux)  # |n| = sqrt((n0^2 + n1^2) + n2^2)
        n_norm += np.square(n1, out=tmp)
        n_norm += np.square(n2, out=tmp)
        np.sqrt(n_norm, out=n_norm)
        cos = np.multiply(n0, u, out=n0)  # n . ray = (n0 u + n1 v) + n2
        cos += np.multiply(n1, v[r0:r1], out=n1)
        cos += n2
        np.abs(cos, out=cos)
        np.multiply(n_norm, ray_norm[r0:r1], out=tmp)
        np.maximum(tmp, 1e-12, out=tmp)
        np.divide(cos, tmp, out=cos)
        np.clip(cos, 0.0, 1.0, out=cos)
        block = theta[r0:r1]
        np.arccos(cos, out=block)
        block[~(n_norm > 0)] = 0.0
    return theta
