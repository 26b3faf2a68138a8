"""The design equations: the unknowns and their layout, the equations of a topology for a
task (whole, partial, point and structured), their text, piece tasks, verification by
forward kinematics, and the :class:`Problem` interface the solvers see.
"""

from handsynth.synthesis.equations._batched import (
    BatchedEquations,
    batched_equations,
)
from handsynth.synthesis.equations._equations import (
    DesignProblem,
)
from handsynth.synthesis.equations._equations_text import (
    equations_text,
)
from handsynth.synthesis.equations._partial_equations import (
    PartialDesignProblem,
    design_problem,
)
from handsynth.synthesis.equations._piece_task import (
    piece_task,
    subtask,
)
from handsynth.synthesis.equations._problem import (
    Problem,
    admission,
    limits_of,
    own_rate_refit,
    restrictor,
    structure_of,
    task_of,
)
from handsynth.synthesis.equations._structured_problem import (
    StructuredProblem,
)
from handsynth.synthesis.equations._variables import (
    DesignCounts,
    DesignVariables,
)
from handsynth.synthesis.equations._verify import (
    verify,
    verify_details,
)

__all__ = [
    "BatchedEquations",
    "DesignCounts",
    "DesignProblem",
    "DesignVariables",
    "PartialDesignProblem",
    "Problem",
    "StructuredProblem",
    "admission",
    "batched_equations",
    "design_problem",
    "equations_text",
    "limits_of",
    "own_rate_refit",
    "piece_task",
    "restrictor",
    "structure_of",
    "subtask",
    "task_of",
    "verify",
    "verify_details",
]
