"""Simulation: a pybullet scene of bricks on the ground and a rendered, noisy RGB-D camera.

Headless on the CPU. Ground truth (``T_camera_brick``) comes with every frame.
"""

from brickfit.sim.camera import Frame, RgbdCamera, look_at
from brickfit.sim.noise import KinectNoise
from brickfit.sim.scene import BRICK_RGBA, BrickScene

__all__ = ["BRICK_RGBA", "BrickScene", "Frame", "KinectNoise", "RgbdCamera", "look_at"]
