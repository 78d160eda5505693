"""Grasp trials in simulation: scenario sampling (``scenario``), the boundary the strategy
sees (``interface``), wheel odometry with drift (``odometry``), the lockstep loop (``loop``),
scoring against the truth (``scoring``), the runner behind ``brickfit trials`` (``runner``), each trial in a process of its own
(``isolation``)
and its pictures (``plots``)."""

from brickfit.trials.loop import PHYSICS_HZ, run_trial
from brickfit.trials.isolation import TrialPool, failure_record
from brickfit.trials.runner import resume_trials, run_trials, summarise
from brickfit.trials.scenario import Scenario, TrialConfig, scaled_intrinsics

__all__ = ["PHYSICS_HZ", "Scenario", "TrialConfig", "TrialPool", "failure_record", "resume_trials", "run_trial",
           "run_trials", "scaled_intrinsics", "summarise"]
