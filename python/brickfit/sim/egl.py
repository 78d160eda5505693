"""One redundant step of pybullet's EGL renderer, skipped through the OpenGL API: the same images.

Every image the EGL plugin renders starts with the shadow-map pass of bullet3's
``GLInstancingRenderer::renderSceneInternal``, which calls ``glGenerateMipmap`` on the 2-D
texture bound to unit 0 then: the renderer's default texture (256 x 256 RGB, every texel
white; its ``init()`` binds it at the start of each pass). On Mesa's llvmpipe that call costs
about a quarter of the image's rendering (65 -> 49 ms of CPU per 640 x 480 image measured
here without it). The mipmaps of a texture whose texels are all the same colour are that
colour at every level, so whichever levels are sampled, and however they are filtered, the
colour read is the same: with the texture's ``GL_TEXTURE_MAX_LEVEL`` at 0 there is nothing
left to generate and the images are unchanged bit for bit (tests/test_sim.py renders them
both ways, tests/test_trials.py a trial, bench/sweep_speed.py every frame of whole trials
against the code before).

The calls go to the calling thread's current OpenGL context, the one the plugin renders with
(it makes its context current when it loads and never changes it). Without an OpenGL library
(libglvnd's ``libOpenGL.so.0``, else ``libGL.so.1``), or if the texture is not found (another
pybullet), nothing changes: the same images, rendered as before.
"""

from __future__ import annotations

import ctypes
import functools
from typing import Optional, Sequence

import numpy as np

_TEXTURE_2D = 0x0DE1
_TEXTURE_BINDING_2D = 0x8069
_TEXTURE_MAX_LEVEL = 0x813D
_TEXTURE_WIDTH, _TEXTURE_HEIGHT, _TEXTURE_INTERNAL_FORMAT = 0x1000, 0x1001, 0x1003
_RGB, _RGBA, _UNSIGNED_BYTE = 0x1907, 0x1908, 0x1401
_PACK_ALIGNMENT = 0x0D05
DEFAULT_TEXTURE_SIZE = (256, 256)  # bullet3's GLInstancingRenderer::init(): 256 x 256 RGB, all 255
DEFAULT_MAX_LEVEL = 1000  # OpenGL's initial GL_TEXTURE_MAX_LEVEL: mipmaps as the renderer made them
MAX_TEXTURE_NAME = 16     # texture names looked at (the plugin makes its default texture first)


@functools.lru_cache(maxsize=1)
def _gl() -> Optional[ctypes.CDLL]:
    """The process's OpenGL entry points, or None."""
    for name in ("libOpenGL.so.0", "libGL.so.1"):
        try:
            lib = ctypes.CDLL(name)
            int_p = ctypes.POINTER(ctypes.c_int)
            lib.glGetIntegerv.argtypes = [ctypes.c_uint, int_p]
            lib.glGetTexLevelParameteriv.argtypes = [ctypes.c_uint, ctypes.c_int, ctypes.c_uint, int_p]
            lib.glGetTexImage.argtypes = [ctypes.c_uint, ctypes.c_int, ctypes.c_uint, ctypes.c_uint, ctypes.c_void_p]
            lib.glIsTexture.argtypes = [ctypes.c_uint]
            lib.glIsTexture.restype = ctypes.c_ubyte
            lib.glBindTexture.argtypes = [ctypes.c_uint, ctypes.c_uint]
            lib.glTexParameteri.argtypes = [ctypes.c_uint, ctypes.c_uint, ctypes.c_int]
            lib.glPixelStorei.argtypes = [ctypes.c_uint, ctypes.c_int]
            for f in (lib.glGetIntegerv, lib.glGetTexLevelParameteriv, lib.glGetTexImage, lib.glBindTexture,
                      lib.glTexParameteri, lib.glPixelStorei):
                f.restype = None
            return lib
        except (OSError, AttributeError):
            continue
    return None


def _get(gl: ctypes.CDLL, name: int) -> int:
    v = ctypes.c_int(0)
    gl.glGetIntegerv(name, ctypes.byref(v))
    return v.value


def default_textures() -> list[int]:
    """The names of the current context's textures that are the renderer's default texture:
    2-D, 256 x 256 RGB, every texel white (empty without a context, an OpenGL library or
    such a texture; it exists once the plugin has rendered an image). The binding of
    ``GL_TEXTURE_2D`` on the active unit is restored."""
    gl = _gl()
    if gl is None:
        return []
    found = []
    bound, alignment = _get(gl, _TEXTURE_BINDING_2D), _get(gl, _PACK_ALIGNMENT)
    gl.glPixelStorei(_PACK_ALIGNMENT, 1)
    try:
        for name in range(1, MAX_TEXTURE_NAME + 1):
            if not gl.glIsTexture(name):
                continue
            gl.glBindTexture(_TEXTURE_2D, name)
            size = []
            for what in (_TEXTURE_WIDTH, _TEXTURE_HEIGHT, _TEXTURE_INTERNAL_FORMAT):
                v = ctypes.c_int(0)
                gl.glGetTexLevelParameteriv(_TEXTURE_2D, 0, what, ctypes.byref(v))
                size.append(v.value)
            w, h, internal = size
            if (w, h) != DEFAULT_TEXTURE_SIZE or internal != _RGB:
                continue
            texels = np.zeros((h, w, 4), np.uint8)
            gl.glGetTexImage(_TEXTURE_2D, 0, _RGBA, _UNSIGNED_BYTE, texels.ctypes.data)
            if np.all(texels == 255):
                found.append(name)
    finally:
        gl.glBindTexture(_TEXTURE_2D, bound)
        gl.glPixelStorei(_PACK_ALIGNMENT, alignment if alignment > 0 else 4)
    return found


def set_max_level(textures: Sequence[int], level: int) -> None:
    """Sets ``GL_TEXTURE_MAX_LEVEL`` of these 2-D textures of the current context: 0 (their
    mipmaps are never generated again) or :data:`DEFAULT_MAX_LEVEL` (as OpenGL makes them).
    The binding of ``GL_TEXTURE_2D`` on the active unit is restored."""
    gl = _gl()
    if gl is None or not textures:
        return
    bound = _get(gl, _TEXTURE_BINDING_2D)
    try:
        for name in textures:
            gl.glBindTexture(_TEXTURE_2D, int(name))
            gl.glTexParameteri(_TEXTURE_2D, _TEXTURE_MAX_LEVEL, int(level))
    finally:
        gl.glBindTexture(_TEXTURE_2D, bound)


def max_level(name: int) -> Optional[int]:
    """``GL_TEXTURE_MAX_LEVEL`` of a 2-D texture of the current context (None without an
    OpenGL library). The binding of ``GL_TEXTURE_2D`` on the active unit is restored."""
    gl = _gl()
    if gl is None:
        return None
    gl.glGetTexParameteriv.argtypes = [ctypes.c_uint, ctypes.c_uint, ctypes.POINTER(ctypes.c_int)]
    gl.glGetTexParameteriv.restype = None
    bound = _get(gl, _TEXTURE_BINDING_2D)
    v = ctypes.c_int(-1)
    try:
        gl.glBindTexture(_TEXTURE_2D, int(name))
        gl.glGetTexParameteriv(_TEXTURE_2D, _TEXTURE_MAX_LEVEL, ctypes.byref(v))
    finally:
        gl.glBindTexture(_TEXTURE_2D, bound)
    return v.value
