"""Dimensional synthesis: tasks, design equations, solvers, verification, design files."""

from handsynth.synthesis._equations import DesignCounts, DesignProblem, DesignVariables
from handsynth.synthesis._solve import Solution, SolveResult, solve
from handsynth.synthesis._task import (
    AccelerationState,
    Task,
    VelocityState,
    load_task,
    random_task,
    save_task,
)
from handsynth.synthesis._verify import verify, verify_details

__all__ = [
    "AccelerationState",
    "DesignCounts",
    "DesignProblem",
    "DesignVariables",
    "Solution",
    "SolveResult",
    "Task",
    "VelocityState",
    "load_task",
    "random_task",
    "save_task",
    "solve",
    "verify",
    "verify_details",
]
