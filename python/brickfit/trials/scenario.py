"""A trial's settings and its random draws: where the brick lies, what the robot is told, and
the seeds of the independent random streams (scenario, camera noise, odometry)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

import brickfit
from brickfit.geometry import require_number
from brickfit.sim.scene import require_renderer
from brickfit.strategy import SCENES
from brickfit.strategy.nets import STRATEGIES

COLOURS: tuple[str, ...] = tuple(brickfit._core.COLOURS)
# The colours this arm can pick out of a stockpile. A blue or orange target's stand-off clear
# of the pile (1.35 / 1.65 m from its centre: its half length and the base's front) is beyond
# the arm's reach (IK within 1 mm to 1.10 m ahead of the base's centre, 2 cm off at 1.15 m);
# two blue trials run by hand gripped 10-14 cm off the plate and moved neighbours 11-57 cm.
PILE_COLOURS: tuple[str, ...] = ("red", "green")
APPEARANCES: tuple[str, ...] = ("rendered", "painted")


@dataclass(frozen=True)
class TrialConfig:
    seed: int = 0
    strategy: str = "nonstop"        # "paper" | "nonstop"
    colour: str = "red"
    distance: tuple[float, float] = (1.5, 2.5)    # m, brick ahead of the base
    lateral: float = 0.4              # m, +- offset
    yaw_deg: float = 90.0             # +- brick yaw
    prior_error: float = 0.3          # m, at most, on the prior location given to the robot
    width: int = 640
    height: int = 480
    fps: float = 30.0
    timeout: float = 25.0             # s of simulation time
    renderer: str = "auto"
    # The strategy's commands act only after its measured compute time (wall clock) has passed
    # in simulation time: what a slow tracker costs.
    delay_by_compute: bool = False
    # Wheel odometry's error, metres per metre driven (with heading drift in proportion, see
    # brickfit.trials.odometry). 0: exact odometry.
    odometry_drift: float = 0.02
    # The camera's colours: "rendered" (the renderer's flat pure colours) or "painted" (painted
    # foam, less saturated, with sensor noise: brickfit.sim.faults.painted_foam; docs/faults.md).
    appearance: str = "rendered"
    # "single": one brick of `colour` on the ground (the thesis's trials). "stockpile": an
    # MBZIRC-like pile (brickfit.sim.stockpile's default rows, plates on every brick, seeded),
    # whose row of `colour` lies where the single brick would (distance, lateral), turned by
    # up to +- pile_yaw_deg; the strategy picks the nearest free brick of `colour` out of it.
    scene: str = "single"
    pile_yaw_deg: float = 20.0

    def __post_init__(self) -> None:
        if not isinstance(self.seed, int) or isinstance(self.seed, bool) or self.seed < 0:
            raise ValueError(f"seed: expected an integer >= 0, got {self.seed!r}")
        if not (isinstance(self.distance, tuple) and len(self.distance) == 2):
            raise ValueError(f"distance: expected (near, far) in metres, got {self.distance!r}")
        for v in self.distance:
            require_number(v, "distance", 0.5, 20.0)
        if not self.distance[0] <= self.distance[1]:
            raise ValueError(f"distance: expected near <= far, got {self.distance}")
        require_number(self.lateral, "lateral", 0.0, 10.0)
        require_number(self.yaw_deg, "yaw_deg", 0.0, 180.0)
        require_number(self.prior_error, "prior_error", 0.0, 5.0)
        require_number(self.fps, "fps", 1.0, 240.0)
        require_number(self.timeout, "timeout", 0.1, 3600.0)
        if not all(isinstance(v, int) and not isinstance(v, bool) for v in (self.width, self.height)):
            raise ValueError(f"width, height: expected integers (px), got {self.width!r}, {self.height!r}")
        if self.width > 4096 or self.height > 4096:
            raise ValueError(f"width, height: expected at most 4096 px, got {self.width}x{self.height}")
        require_renderer(self.renderer)
        if self.appearance not in APPEARANCES:
            raise ValueError(f"appearance: expected one of {APPEARANCES}, got {self.appearance!r}")
        if self.strategy not in STRATEGIES:
            raise ValueError(f"strategy: expected one of {STRATEGIES}, got {self.strategy!r}")
        if self.colour not in COLOURS:
            raise ValueError(f"colour: expected one of {COLOURS}, got {self.colour!r}")
        if self.width < 16 or self.height < 16:
            raise ValueError(f"width, height: expected at least 16 px, got {self.width}x{self.height}")
        if self.scene not in SCENES:
            raise ValueError(f"scene: expected one of {SCENES}, got {self.scene!r}")
        if self.scene == "stockpile" and self.colour not in PILE_COLOURS:
            raise ValueError(f"colour: expected one of {PILE_COLOURS} for a stockpile target (a {self.colour} brick's "
                             f"stand-off clear of the pile is beyond this arm's 1.10 m reach), got {self.colour!r}")
        require_number(self.pile_yaw_deg, "pile_yaw_deg", 0.0, 45.0)
        require_number(self.odometry_drift, "odometry_drift", 0.0, 1.0)
        if not 0.0 <= self.odometry_drift < 1.0:
            raise ValueError(f"odometry_drift: expected metres per metre in [0, 1), got {self.odometry_drift}")


@dataclass(frozen=True)
class Scenario:
    """What one seed draws. ``seeds`` are the integer seeds of the independent streams.
    In a stockpile scene ``distance``, ``lateral`` and ``yaw`` place the row of the target's
    colour (its centre, the bricks' yaw)."""

    distance: float
    lateral: float
    yaw: float
    prior_xy: npt.NDArray[np.float64]
    prior_error: float
    seeds: dict[str, int]

    @staticmethod
    def sample(cfg: TrialConfig) -> "Scenario":
        """Independent streams from one seed (``numpy.random.SeedSequence.spawn``): the
        scenario's draws, the camera's noise and the odometry's errors never share numbers."""
        children = np.random.SeedSequence(cfg.seed).spawn(3)
        seeds = {name: int(c.generate_state(1)[0]) for name, c in zip(("scenario", "camera", "odometry"), children)}
        rng = np.random.default_rng(seeds["scenario"])
        dist = float(rng.uniform(*cfg.distance))
        lateral = float(rng.uniform(-cfg.lateral, cfg.lateral))
        span = cfg.yaw_deg if cfg.scene == "single" else cfg.pile_yaw_deg
        yaw = float(np.radians(rng.uniform(-span, span)))
        err_dir = rng.uniform(0, 2 * np.pi)
        err_len = float(cfg.prior_error * np.sqrt(rng.uniform()))
        prior = np.array([dist, lateral]) + err_len * np.array([np.cos(err_dir), np.sin(err_dir)])
        return Scenario(dist, lateral, yaw, prior, err_len, {"trial": cfg.seed, **seeds})


def scaled_intrinsics(width: int, height: int) -> brickfit.CameraIntrinsics:
    """The Kinect-like camera (fx = fy = 525 px at 640 px wide) at another resolution."""
    f = 525.0 * width / 640
    return brickfit.CameraIntrinsics(fx=f, fy=f, cx=(width - 1) / 2, cy=(height - 1) / 2,
                                     width=width, height=height)
