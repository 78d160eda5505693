"""Wall builds in simulation (docs/wall.md): the arena (:mod:`~brickfit.wallbuild.arena`), one
build in lockstep with the truth's score (:mod:`~brickfit.wallbuild.loop`); the strategy is
:mod:`brickfit.strategy.wall_policy` and its net :mod:`brickfit.strategy.wall_net`."""

from brickfit.wallbuild.loop import BuildConfig, run_build

__all__ = ["BuildConfig", "run_build"]
