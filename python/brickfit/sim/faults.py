"""Sensor, scene and lighting faults applied to rendered frames (seeded), for the fault
benchmark (bench/faults.py) and tests/test_faults.py. Each per-frame fault maps (rgb, depth,
brick mask, rng) to a new (rgb, depth); sequence faults (dropped frames, an occlusion, a run
of all-zero depth) act on a list of frames. The brick mask is the truth's silhouette (the
projected box), so a fault can target the brick's own pixels. docs/faults.md says what each
models and why these sizes.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Callable

import cv2
import numpy as np
import numpy.typing as npt

from brickfit import _core
from brickfit.sim.camera import Frame, brick_mask  # noqa: F401 - brick_mask is part of this API

Image = npt.NDArray[np.uint8]
Depth = npt.NDArray[np.float32]
Mask = npt.NDArray[np.bool_]
FrameFault = Callable[[Image, Depth, Mask, np.random.Generator], tuple[Image, Depth]]


# --- depth faults ----------------------------------------------------------------------------

def depth_dropout(share: float) -> FrameFault:
    """Holes in the brick's depth: `share` of its pixels lose their depth (0), in blobs of a
    few pixels (what sunlight, a dark or glossy patch does to a structured-light sensor)."""
    def apply(rgb: Image, depth: Depth, mask: Mask, rng: np.random.Generator) -> tuple[Image, Depth]:
        holes = np.zeros(mask.shape, np.uint8)
        ys, xs = np.nonzero(mask)
        target = int(share * len(ys))
        while len(ys) and int((holes.astype(bool) & mask).sum()) < target:
            for i in rng.integers(0, len(ys), 16):
                cv2.circle(holes, (int(xs[i]), int(ys[i])), int(rng.integers(1, 5)), 1, -1)
        out = depth.copy()
        out[holes.astype(bool) & mask] = 0.0
        return rgb, out
    return apply


def ir_shadow(width_px: int) -> FrameFault:
    """The IR projector's shadow: a band of no depth `width_px` wide on the background beside the
    brick's left edges (the projector sits to the camera's right)."""
    def apply(rgb: Image, depth: Depth, mask: Mask, rng: np.random.Generator) -> tuple[Image, Depth]:
        m = mask.astype(np.uint8)
        grown = cv2.dilate(m, np.ones((1, 2 * width_px + 1), np.uint8), anchor=(2 * width_px, 0))
        out = depth.copy()
        out[(grown > 0) & ~mask] = 0.0
        return rgb, out
    return apply


def flying_pixels(width_px: int) -> FrameFault:
    """Mixed pixels at the silhouette: within `width_px` of the brick's outline, on both sides,
    the depth is a random blend of the brick's and the background's."""
    def apply(rgb: Image, depth: Depth, mask: Mask, rng: np.random.Generator) -> tuple[Image, Depth]:
        m = mask.astype(np.uint8)
        k = np.ones((2 * width_px + 1, 2 * width_px + 1), np.uint8)
        band = (cv2.dilate(m, k) > 0) & ~(cv2.erode(m, k) > 0)
        fg = cv2.dilate(np.where(mask, depth, 0).astype(np.float32), k)   # the brick's depth nearby
        bg = cv2.dilate(np.where(~mask, depth, 0).astype(np.float32), k)  # the background's
        t = rng.uniform(0.0, 1.0, mask.shape).astype(np.float32)
        out = depth.copy()
        blend = band & (fg > 0) & (bg > 0)
        out[blend] = (t * fg + (1 - t) * bg)[blend]
        return rgb, out
    return apply


def zero_depth() -> FrameFault:
    """A frame whose depth is all zero (a driver's hiccup)."""
    def apply(rgb: Image, depth: Depth, mask: Mask, rng: np.random.Generator) -> tuple[Image, Depth]:
        return rgb, np.zeros_like(depth)
    return apply


def misregistration(dx: int, dy: int) -> FrameFault:
    """Depth registered to colour `dx`, `dy` pixels off (a wrong extrinsic calibration)."""
    def apply(rgb: Image, depth: Depth, mask: Mask, rng: np.random.Generator) -> tuple[Image, Depth]:
        out = np.zeros_like(depth)
        h, w = depth.shape
        ys, yd = (slice(0, h - dy), slice(dy, h)) if dy >= 0 else (slice(-dy, h), slice(0, h + dy))
        xs, xd = (slice(0, w - dx), slice(dx, w)) if dx >= 0 else (slice(-dx, w), slice(0, w + dx))
        out[yd, xd] = depth[ys, xs]
        return rgb, out
    return apply


# --- colour faults ---------------------------------------------------------------------------

def motion_blur(length_px: int, angle: float = 0.0) -> FrameFault:
    """The colour image smeared along a line of `length_px` pixels at `angle` radians (a turn
    at speed during a 10-20 ms exposure); depth is untouched (its own exposure is shorter)."""
    def apply(rgb: Image, depth: Depth, mask: Mask, rng: np.random.Generator) -> tuple[Image, Depth]:
        k = np.zeros((length_px, length_px), np.float32)
        c = (length_px - 1) / 2
        d = np.array([np.cos(angle), np.sin(angle)]) * c
        cv2.line(k, (int(round(c - d[0])), int(round(c - d[1]))), (int(round(c + d[0])), int(round(c + d[1]))), 1.0)
        return cv2.filter2D(rgb, -1, k / k.sum()), depth
    return apply


def brightness(gain: float) -> FrameFault:
    """Every channel times `gain`, clipped to 255 (exposure too long or too short)."""
    def apply(rgb: Image, depth: Depth, mask: Mask, rng: np.random.Generator) -> tuple[Image, Depth]:
        return np.clip(rgb.astype(np.float32) * gain, 0, 255).astype(np.uint8), depth
    return apply


def blackbody_rgb(kelvin: float) -> npt.NDArray[np.float64]:
    """The (linear-ish) RGB of a black body at `kelvin` (Tanner Helland's fit of the CIE data,
    1000-40000 K), normalised to green = 1."""
    t = kelvin / 100.0
    r = 255.0 if t <= 66 else 329.698727446 * (t - 60) ** -0.1332047592
    g = 99.4708025861 * np.log(t) - 161.1195681661 if t <= 66 else 288.1221695283 * (t - 60) ** -0.0755148492
    b = 255.0 if t >= 66 else (0.0 if t <= 19 else 138.5177312231 * np.log(t - 10) - 305.0447927307)
    rgb = np.clip([r, g, b], 1.0, 255.0)
    return rgb / rgb[1]


def colour_cast(kelvin_error: float, scene_kelvin: float = 5500.0) -> FrameFault:
    """White balance set for `scene_kelvin + kelvin_error` under light of `scene_kelvin`: the
    channels are scaled by the ratio of the two black bodies' colours (a positive error: the
    camera expects bluer light than there is and the image turns orange; negative: blue)."""
    gains = blackbody_rgb(scene_kelvin) / blackbody_rgb(scene_kelvin + kelvin_error)

    def apply(rgb: Image, depth: Depth, mask: Mask, rng: np.random.Generator) -> tuple[Image, Depth]:
        return np.clip(rgb.astype(np.float32) * gains.astype(np.float32), 0, 255).astype(np.uint8), depth
    return apply


def hard_shadow(darkness: float = 0.35) -> FrameFault:
    """A hard shadow across the brick: the half-plane on one side of a random line through
    the brick's pixels keeps `darkness` of its light (a pole, the robot's arm, in sunlight)."""
    def apply(rgb: Image, depth: Depth, mask: Mask, rng: np.random.Generator) -> tuple[Image, Depth]:
        ys, xs = np.nonzero(mask)
        if not len(ys):
            return rgb, depth
        i = int(rng.integers(0, len(ys)))
        angle = rng.uniform(0, np.pi)
        h, w = mask.shape
        yy, xx = np.mgrid[0:h, 0:w]
        side = (xx - xs[i]) * np.sin(angle) - (yy - ys[i]) * np.cos(angle) > 0
        out = rgb.astype(np.float32)
        out[side] *= darkness
        return out.astype(np.uint8), depth
    return apply


def specular_highlight(share: float = 0.15) -> FrameFault:
    """A saturated highlight on the brick (sun on the glossy plate or paint): an ellipse of
    clipped white over `share` of its pixels, and no depth there (the sensor is blinded too)."""
    def apply(rgb: Image, depth: Depth, mask: Mask, rng: np.random.Generator) -> tuple[Image, Depth]:
        ys, xs = np.nonzero(mask)
        if not len(ys):
            return rgb, depth
        r = max(2, int(np.sqrt(share * len(ys) / np.pi)))
        spot = np.zeros(mask.shape, np.uint8)
        cy, cx = int(np.mean(ys)), int(np.mean(xs))
        cv2.ellipse(spot, (cx, cy), (int(1.4 * r), int(r / 1.4)), float(rng.uniform(0, 180)), 0, 360, 1, -1)
        hit = spot.astype(bool) & mask
        out_rgb, out_depth = rgb.copy(), depth.copy()
        out_rgb[hit] = 255
        out_depth[hit] = 0.0
        return out_rgb, out_depth
    return apply


def painted_foam(saturation: float = 0.6, noise_dn: float = 2.0, shot: float = 0.02) -> FrameFault:
    """What a real camera makes of a real brick, beyond the renderer's flat pure colours:
    painted foam is less saturated (the brick's pixels' chroma times `saturation`, towards their
    own grey) and the sensor adds noise (Gaussian, `noise_dn` + `shot` x intensity digital
    numbers per channel). Apply it first, then the lighting faults."""
    def apply(rgb: Image, depth: Depth, mask: Mask, rng: np.random.Generator) -> tuple[Image, Depth]:
        out = rgb.astype(np.float32)
        grey = out.mean(axis=2, keepdims=True)
        out = np.where(mask[..., None], grey + saturation * (out - grey), out)
        out += rng.standard_normal(out.shape).astype(np.float32) * (noise_dn + shot * out)
        return np.clip(out, 0, 255).astype(np.uint8), depth
    return apply


def chain(*steps: FrameFault) -> FrameFault:
    """The faults one after another (each with its own random stream)."""
    def apply(rgb: Image, depth: Depth, mask: Mask, rng: np.random.Generator) -> tuple[Image, Depth]:
        for step, child in zip(steps, rng.spawn(len(steps))):
            rgb, depth = step(rgb, depth, mask, child)
        return rgb, depth
    return apply


# --- applying them ---------------------------------------------------------------------------

def apply_to_frames(frames: list[Frame], truths: list[np.ndarray], fault: FrameFault, camera: _core.CameraIntrinsics,
                    brick: _core.Brick, seed: int = 0) -> list[Frame]:
    """The fault applied to every frame (its own stream per frame, from `seed`)."""
    out = []
    for k, (f, T) in enumerate(zip(frames, truths)):
        rng = np.random.default_rng([seed, k])
        rgb, depth = fault(f.rgb, f.depth, brick_mask(camera, brick, T), rng)
        out.append(replace(f, rgb=np.ascontiguousarray(rgb), depth=np.ascontiguousarray(depth, dtype=np.float32)))
    return out


def kept_after_drops(count: int, seed: int = 0, gap: tuple[int, int] = (2, 5), every: int = 8) -> list[int]:
    """Frames lost in transit: the indices of the frames delivered out of `count`, when after
    every `every` frames delivered 2-5 are dropped (the delivered frames keep their true
    stamps, so the gaps show)."""
    rng = np.random.default_rng(seed)
    out: list[int] = []
    k = 0
    while k < count:
        out.extend(range(k, min(k + every, count)))
        k += every + int(rng.integers(gap[0], gap[1] + 1))
    return out


def occlude(frames: list[Frame], start: int, count: int, camera: _core.CameraIntrinsics, brick: _core.Brick,
            truths: list[np.ndarray], rgb_value: int = 120, distance: float = 0.35) -> list[Frame]:
    """`count` frames from `start` with the brick wholly hidden by a grey occluder
    `distance` metres in front of the camera (an arm, a person passing)."""
    out = list(frames)
    for k in range(start, min(start + count, len(frames))):
        f = frames[k]
        m = cv2.dilate(brick_mask(camera, brick, truths[k]).astype(np.uint8), np.ones((41, 41), np.uint8)) > 0
        rgb, depth = f.rgb.copy(), f.depth.copy()
        rgb[m] = rgb_value
        depth[m] = distance
        out[k] = replace(f, rgb=rgb, depth=depth)
    return out


def zero_depth_run(frames: list[Frame], start: int, count: int) -> list[Frame]:
    """`count` frames from `start` whose depth is all zero."""
    out = list(frames)
    for k in range(start, min(start + count, len(frames))):
        out[k] = replace(frames[k], depth=np.zeros_like(frames[k].depth))
    return out
