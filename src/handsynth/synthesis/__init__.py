"""Dimensional synthesis: tasks, design equations, solvers, verification, design files."""

from handsynth.synthesis._task import (
    AccelerationState,
    Task,
    VelocityState,
    load_task,
    random_task,
    save_task,
)

__all__ = [
    "AccelerationState",
    "Task",
    "VelocityState",
    "load_task",
    "random_task",
    "save_task",
]
