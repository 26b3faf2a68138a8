"""The method ``"continuation"``: walk from hands that meet the requirements to the task.

A random hand of the topology whose joint values at the task's poses lie inside the joint
ranges solves its own task exactly. Each start of this method

1. **draws such start hands** (:func:`start_hand`): joint axes random lines through
   points in a ball of the task's size about the centroid of its fingertip positions
   (prismatic joints a direction), joint values at poses 2..m uniform in the middle
   :data:`RANGE_SHARE` of each joint's range (revolute joints without a range within
   :data:`FREE_ANGLE`, prismatic ones within half the task's size), joint rates and
   accelerations normal. Its fingertip frames at pose 1 are the task's own (the design
   equations see only the displacements from pose 1, so they fit exactly). Of
   :data:`CANDIDATE_HANDS` such hands drawn, the one whose displacements are nearest the
   task's (rotation angle plus translation over the task's size, summed) is kept: the
   shorter the way, the likelier the path arrives;
2. **deforms the start hand's task into the user's task**, ``t`` from 0 to 1 (a parameter
   homotopy, :class:`TaskHomotopy`): every fingertip's displacement from pose 1 moves on
   the screw from the start hand's to the task's (:func:`handsynth.kinematics.dq_interpolate`),
   twists and accelerations linearly; the design equations, with the task's scaling,
   stay those of :class:`~handsynth.synthesis.equations._equations.DesignProblem` at every ``t``
   (:meth:`DesignProblem.retargeted`);
3. **tracks the start hand along the way**
   (:func:`handsynth.synthesis.solvers._path_tracking.track_path`:
   tangent predictor, minimum-norm Gauss-Newton corrector, adaptive step). With joint
   ranges the unknowns are those of :class:`~handsynth.synthesis.solvers._ranged.RangedProblem`
   (every limited value ``c + h sin(u)``), so every point of the path, its end included,
   is within the ranges; where the path would leave a range it folds back in ``t`` and
   its step collapses: the path is abandoned there, as are paths that diverge (a joint
   axis farther than :data:`DIVERGED` times the task's size from the origin) or take too
   many steps, and the next start draws a new hand.

A hand whose fingers share no joint (fingers on a palm without wrist joints:
:func:`independent_parts`) is solved finger by finger: the fingers are independent parts
of the design equations, and a path of the whole hand arrives only when every finger's
does. Each finger's problem (its own task,
:func:`~handsynth.synthesis.equations._piece_task.subtask`;
its joints' ranges) is solved by continuation in its share of the time left, and the
``i``-th designs of the fingers make the ``i``-th design of the hand.

A path end is polished and verified through forward kinematics like every candidate
(:mod:`handsynth.synthesis.solvers._candidates`). Start ``k`` draws all its numbers from its
own generator (:func:`~handsynth.synthesis.solvers._starts.start_generator`), so results depend
on the seed only (except where the time limit cuts a run).

On a task with free parameters and joint ranges, each start first fits a hand within the
ranges to the task by bounded least squares (the ranges as bounds on the joint values,
:func:`~handsynth.synthesis.solvers._bounded.bounded_fit`); an exact fit is the start's design,
and a fit that stalls is the start hand (its own task near the user's) of the path. The
random start hands above remain the start of a square task's path. On a task with free
parameters (a family of exact designs at every ``t``) the path is tracked in the plain
unknowns, stepping in ``t`` with minimum-norm steps, and steered
within the family after every step: joint values beyond :data:`STEER_SHARE` of their half
range are pushed back towards the centre along the family, and a step that would leave a
range is refused (halved), so a path that cannot keep within the ranges is abandoned by
its step collapsing. On a square task the path is tracked along its arc length in the
ranged unknowns, through turning points. Measured (``benchmarks/bench_continuation.py``,
``docs/performance.md``): on families with joint ranges most paths arrive and the method
finds in-range designs several times faster than the multistart, so ``"default"`` runs it
there; on square tasks real paths fold back long before they arrive, and the default
there is the method ``"screened"``
(:mod:`~handsynth.synthesis.solvers._screened`). Tasks whose fingertips fix points or
point-directions (:class:`~handsynth.synthesis.equations._partial_equations.PartialDesignProblem`)
and problems of other forms are solved by the multistart instead, and the result says
so (its ``method``).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from handsynth.kinematics import (
    HandKinematics,
    dq_conjugate,
    dq_interpolate,
    dq_multiply,
    dq_to_rotation_translation,
    random_line,
)
from handsynth.synthesis.equations import DesignProblem, DesignVariables, subtask
from handsynth.synthesis.solvers._bounded import bounded_fit, bounded_start
from handsynth.synthesis.solvers._candidates import CandidateSieve, SolutionLog
from handsynth.synthesis.solvers._multistart import solve_multistart
from handsynth.synthesis.solvers._path_tracking import PathOptions, track_path
from handsynth.synthesis.solvers._ranged import RangedProblem
from handsynth.synthesis.solvers._solution import Solution, SolveOptions, SolveResult, run_result
from handsynth.synthesis.solvers._starts import Attempt, run_starts
from handsynth.topology import Topology

__all__ = [
    "CANDIDATE_HANDS",
    "PATH_OPTIONS",
    "TaskHomotopy",
    "continuation_attempt",
    "independent_parts",
    "solve_continuation",
    "start_hand",
    "supports_continuation",
]

#: Share of each joint range (about its centre) the start hands' values are drawn from.
RANGE_SHARE = 0.9
#: Largest start value (radians) of a revolute joint without a range.
FREE_ANGLE = 1.0
#: Start hands drawn per start; the one nearest the task is tracked.
CANDIDATE_HANDS = 16
#: Share of a half range beyond which a joint value is steered back (tasks with free
#: parameters).
STEER_SHARE = 0.5
#: A path whose joint axes pass farther than this many task sizes from the origin diverges.
DIVERGED = 100.0

PATH_OPTIONS = PathOptions(steer_move=0.5)
"""The tracker's settings for design equations (scaled residuals, ``t`` in [0, 1])."""


def supports_continuation(problem: object) -> bool:
    """Whether the method can run on ``problem``: the frame design equations
    (:class:`DesignProblem`), plain or with ranges (:class:`RangedProblem`)."""
    base = problem.problem if isinstance(problem, RangedProblem) else problem
    return type(base) is DesignProblem


def _parts(problem: DesignProblem | RangedProblem) -> tuple[DesignProblem, dict]:
    if isinstance(problem, RangedProblem):
        return problem.problem, problem.limits
    return problem, {}


def _task_centroid(problem: DesignProblem) -> np.ndarray:
    positions = dq_to_rotation_translation(np.asarray(problem.task.poses, dtype=float))[1]
    return positions.reshape(-1, 3).mean(axis=0)


def _draw_hand(
    problem: DesignProblem, limits: dict, rng: np.random.Generator, centroid: np.ndarray
) -> DesignVariables:
    n, m = problem.n_joints, problem.n_poses
    ell = problem.length_scale
    prismatic = problem.kinematics.prismatic
    axes = random_line(rng, ell, n, center=centroid)
    axes[prismatic, 3:] = 0.0
    spread = np.where(prismatic, 0.5 * ell, FREE_ANGLE)
    centre = np.zeros(n)
    for j, (lo, hi) in limits.items():
        centre[j] = 0.5 * (lo + hi)
        spread[j] = 0.5 * (hi - lo) * RANGE_SHARE
    values = np.zeros((n, m))
    values[:, 1:] = centre[:, None] + spread[:, None] * rng.uniform(-1.0, 1.0, size=(n, m - 1))
    rates = rng.normal(size=(n, problem.n_velocity_states))
    accelerations = rng.normal(size=(n, problem.n_acceleration_states))
    _, twists, accels = problem.task_data
    rates *= _motion_scale(twists, prismatic, ell)[:, None]
    accelerations *= _motion_scale(accels, prismatic, ell)[:, None]
    return DesignVariables(axes, values, rates, accelerations)


def _motion_scale(data: np.ndarray, prismatic: np.ndarray, ell: float) -> np.ndarray:
    if data.size == 0:
        return np.ones(len(prismatic))
    ang = float(np.sqrt(np.mean(np.sum(data[..., :3] ** 2, axis=-1))))
    lin = float(np.sqrt(np.mean(np.sum(data[..., 3:] ** 2, axis=-1))))
    return np.where(prismatic, lin if lin > 1e-12 else ell, ang if ang > 1e-12 else 1.0)


def hand_task_data(
    problem: DesignProblem, hand: DesignVariables
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """What ``hand`` does, shaped as :attr:`DesignProblem.task_data`: its displacements
    from pose 1 (m-1, b, 8), its fingertip twists and accelerations."""
    kin: HandKinematics = problem.kinematics
    displacements = kin.displacements(hand.axes, hand.values[:, 1:].T)  # (m-1, b, 8)
    twists = [
        kin.fingertip_twists(hand.axes, hand.values[:, k], hand.rates[:, r])
        for r, k in enumerate(problem.velocity_poses)
    ]
    accels = [
        kin.fingertip_accelerations(
            hand.axes,
            hand.values[:, problem.velocity_poses[r]],
            hand.rates[:, r],
            hand.accelerations[:, s],
        )
        for s, r in enumerate(problem.acceleration_velocity)
    ]
    b = problem.n_fingertips
    return (
        displacements,
        np.array(twists).reshape(-1, b, 6),
        np.array(accels).reshape(-1, b, 6),
    )


def _distance(problem: DesignProblem, displacements: np.ndarray, targets: np.ndarray) -> float:
    """Sum over fingertips and poses of the rotation angle plus the translation (over the
    task's size) of the displacement from one to the other."""
    rel = dq_multiply(dq_conjugate(displacements), targets)
    q, t = dq_to_rotation_translation(rel)
    angle = 2.0 * np.arccos(np.clip(np.abs(q[..., 0]), 0.0, 1.0))
    return float(np.sum(angle) + np.sum(np.linalg.norm(t, axis=-1)) / problem.length_scale)


def start_hand(
    problem: DesignProblem | RangedProblem,
    rng: np.random.Generator,
    candidates: int = CANDIDATE_HANDS,
) -> DesignVariables:
    """A start hand for ``problem`` within its joint ranges: the nearest to the task of
    ``candidates`` random ones (module docstring)."""
    base, limits = _parts(problem)
    centroid = _task_centroid(base)
    targets = base.task_data[0]
    best, best_distance = None, np.inf
    for _ in range(max(1, int(candidates))):
        hand = _draw_hand(base, limits, rng, centroid)
        distance = _distance(base, hand_task_data(base, hand)[0], targets)
        if distance < best_distance:
            best, best_distance = hand, distance
    assert best is not None
    return best


class TaskHomotopy:
    """The design equations of a task moving from a start hand's task (``t = 0``) to the
    problem's own (``t = 1``): module docstring, item 2.

    Parameters
    ----------
    problem : DesignProblem or RangedProblem
        The problem at ``t = 1`` (its unknowns are the homotopy's).
    start : tuple of ndarray
        The task data at ``t = 0``, shaped as :attr:`DesignProblem.task_data`.
    steer_limits : dict of int to (float, float), optional
        Joint ranges (as :class:`RangedProblem` takes them) to steer a plain problem's
        family of solutions by (:meth:`steer`, :meth:`left_requirements`).
    """

    def __init__(
        self,
        problem: DesignProblem | RangedProblem,
        start: tuple[np.ndarray, np.ndarray, np.ndarray],
        steer_limits: dict[int, tuple[float, float]] | None = None,
    ) -> None:
        self.problem = problem
        self.steer = None
        self.left_requirements = None
        if steer_limits and not isinstance(problem, RangedProblem):
            self._ranges = _value_ranges(problem, steer_limits)
            self.steer = self._steer
            self.left_requirements = self._left
        self.base, self.limits = _parts(problem)
        self.start = tuple(np.asarray(a, dtype=float) for a in start)
        self.target = self.base.task_data
        self._axis_limit = DIVERGED * self.base.length_scale
        self.free_parameters = int(self.base.counts.free_parameters)
        """Free parameters of the design equations (the tracker steps in ``t`` when > 0)."""
        self._at: tuple[float, DesignProblem | RangedProblem] | None = None

    def data(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The task data at ``t``."""
        displacements = dq_interpolate(self.start[0], self.target[0], t)
        twists = (1.0 - t) * self.start[1] + t * self.target[1]
        accels = (1.0 - t) * self.start[2] + t * self.target[2]
        return displacements, twists, accels

    def problem_at(self, t: float) -> DesignProblem | RangedProblem:
        """The design problem at ``t`` (the last one is kept)."""
        if self._at is not None and self._at[0] == t:
            return self._at[1]
        if t == 1.0:
            problem = self.problem
        else:
            plain = self.base.retargeted(*self.data(t))
            problem = (
                self.problem.with_problem(plain)
                if isinstance(self.problem, RangedProblem)
                else plain
            )
        self._at = (t, problem)
        return problem

    def residual(self, x: np.ndarray, t: float) -> np.ndarray:
        """``H(x, t)``."""
        return self.problem_at(t).residual(x)

    def jacobian(self, x: np.ndarray, t: float) -> np.ndarray:
        """``dH/dx`` at ``(x, t)``."""
        return self.problem_at(t).jacobian(x)

    def t_derivative(self, x: np.ndarray, t: float) -> np.ndarray:
        """``dH/dt`` by central differences of the task data (the equations are linear in
        it, up to the sign each pose's dual quaternion is compared with)."""
        delta = 1e-6
        lo, hi = max(0.0, t - delta), min(1.0, t + delta)
        low = self.base.retargeted(*self.data(lo))
        high = self.base.retargeted(*self.data(hi))
        if isinstance(self.problem, RangedProblem):
            low, high = self.problem.with_problem(low), self.problem.with_problem(high)
        return (high.residual(x) - low.residual(x)) / (hi - lo)

    def _ratios(self, x: np.ndarray) -> np.ndarray:
        cols, centre, half = self._ranges
        return (x[cols] - centre) / half

    def _steer(self, x: np.ndarray) -> np.ndarray:
        """Gradient of the sum of ``(|v - c| / h - STEER_SHARE)^2`` over the limited joint
        values beyond :data:`STEER_SHARE` of their half range."""
        cols, _, half = self._ranges
        ratio = self._ratios(x)
        excess = np.maximum(np.abs(ratio) - STEER_SHARE, 0.0)
        gradient = np.zeros_like(x)
        gradient[cols] = 2.0 * excess * np.sign(ratio) / half
        return gradient

    def _left(self, x: np.ndarray) -> bool:
        """Whether a limited joint value is outside its range."""
        return bool(np.any(np.abs(self._ratios(x)) > 1.0))

    def diverged(self, x: np.ndarray) -> bool:
        """Whether a joint axis has gone farther than :data:`DIVERGED` task sizes."""
        axes = self.problem.unpack(x).axes
        return bool(np.max(np.linalg.norm(axes[:, 3:], axis=-1)) > self._axis_limit)


def _value_ranges(
    problem: DesignProblem, limits: dict[int, tuple[float, float]]
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Columns of ``x`` holding limited joint values, their range centres and half widths."""
    probe = problem.unpack(np.arange(1.0, problem.n_unknowns + 1.0))
    cols, centre, half = [], [], []
    for joint, (lo, hi) in sorted(limits.items()):
        for index in probe.values[joint, 1:]:
            cols.append(int(index) - 1)
            centre.append(0.5 * (lo + hi))
            half.append(max(0.5 * (hi - lo), 1e-12))
    return np.array(cols, dtype=np.intp), np.array(centre), np.array(half)


def continuation_attempt(
    problem: DesignProblem | RangedProblem,
    rng: np.random.Generator,
    deadline: float | None,
    options: PathOptions = PATH_OPTIONS,
) -> Attempt:
    """One start: a start hand (:func:`start_hand`) tracked to the task."""
    base, limits = _parts(problem)
    if limits and base.counts.free_parameters > 0:
        # a family: a hand within the ranges fitted to the task (exact, or the start hand
        # of a short path), tracked in the plain unknowns, steered away from the range ends
        fit = bounded_fit(base, limits, bounded_start(base, limits, rng))
        end = problem.pack(base.unpack(fit.x))
        if fit.residual <= options.end_tolerance:
            return Attempt((end,), fit.residual, fit.evaluations, end)
        hand = base.unpack(fit.x)
        data = hand_task_data(base, hand)
        path = track_path(TaskHomotopy(base, data, limits), fit.x, options, deadline)
        end = problem.pack(base.unpack(path.x))
    else:
        hand = start_hand(problem, rng)
        data = hand_task_data(base, hand)
        path = track_path(TaskHomotopy(problem, data), problem.pack(hand), options, deadline)
        end = path.x
    if not path.arrived:
        return Attempt((), float("inf"), path.jacobians, None)
    return Attempt((end,), path.residual, path.jacobians, end)


def independent_parts(topology: Topology) -> list[tuple[Topology, tuple[int, ...]]]:
    """The subtrees of a hand that share no joint (fingers on a palm without a wrist
    joint): each as a topology and its edges in the whole; one part when they share."""
    common = topology.common_edges
    if any(topology.joints[k - 1] for k in common):
        return [(topology, tuple(range(1, topology.n_edges + 1)))]
    top = common[-1] if common else 0
    children = topology.children(top)
    if len(children) < 2:
        return [(topology, tuple(range(1, topology.n_edges + 1)))]
    return [
        topology.induced((c, *topology.subtree_edges(c)), root=top, contacts=topology.fingertips)
        for c in children
    ]


def _part_problems(
    problem: DesignProblem | RangedProblem,
) -> list[tuple[DesignProblem | RangedProblem, np.ndarray]]:
    """The design problems of the independent parts (:func:`independent_parts`) and
    their joints as indices of the whole's."""
    base, _ = _parts(problem)
    topology = base.topology
    first_joint = np.cumsum([0, *(len(types) for types in topology.joints)])
    out = []
    for part, edges in independent_parts(topology):
        joints = np.concatenate(
            [np.arange(first_joint[k - 1], first_joint[k]) for k in edges]
        ).astype(np.intp)
        tips = [i for i, f in enumerate(topology.fingertips) if f in edges]
        part_problem = DesignProblem(part, subtask(base.task, tips, part.fingertips))
        if isinstance(problem, RangedProblem):
            part_problem = problem.restricted(part_problem, list(joints), at_root=True)
        out.append((part_problem, joints))
    return out


def _solve_by_parts(
    problem: DesignProblem | RangedProblem,
    parts: list[tuple[DesignProblem | RangedProblem, np.ndarray]],
    options: SolveOptions,
) -> SolveResult:
    """Each independent part solved by continuation on its own, the i-th designs of the
    parts assembled into the i-th design of the whole, which is polished, verified and
    deduplicated like any candidate."""
    log = SolutionLog(options)
    sieve = CandidateSieve(problem, options.dedup_tolerance, options.known)
    n_starts = 0
    found: list[list[Solution]] = []
    for k, (part, _) in enumerate(parts):
        left = options.time_limit - log.elapsed
        if left <= 0:
            break
        result = run_starts(
            part,
            continuation_attempt,
            replace(
                options,
                time_limit=left / (len(parts) - k),
                callback=None,
                on_progress=None,
                known=(),
                max_starts=options.max_starts,
            ),
            "continuation",
        )
        n_starts += result.n_starts
        found.append(result.solutions)
        log.progress(n_starts, sieve.best_residual)
        if not result.solutions:
            break
    base, _ = _parts(problem)
    if len(found) == len(parts) and all(found):
        for i in range(max(len(f) for f in found)):
            design = _assemble(base, parts, [f[min(i, len(f) - 1)] for f in found])
            accepted = sieve.accept(problem.pack(design))
            if accepted is not None:
                log.add(*accepted, start=found[0][min(i, len(found[0]) - 1)].start or 0)
                if log.done:
                    break
    return run_result(
        log.solutions, sieve.best_residual, n_starts, log.elapsed, options, "continuation"
    )


def _assemble(
    base: DesignProblem,
    parts: list[tuple[DesignProblem | RangedProblem, np.ndarray]],
    designs: list[Solution],
) -> DesignVariables:
    n, m = base.n_joints, base.n_poses
    axes, values = np.zeros((n, 6)), np.zeros((n, m))
    rates = np.zeros((n, base.n_velocity_states))
    accelerations = np.zeros((n, base.n_acceleration_states))
    for (_, joints), solution in zip(parts, designs, strict=True):
        v = solution.variables
        axes[joints], values[joints] = v.axes, v.values
        rates[joints], accelerations[joints] = v.rates, v.accelerations
    return DesignVariables(axes, values, rates, accelerations)


def solve_continuation(problem: DesignProblem, options: SolveOptions) -> SolveResult:
    """The method ``"continuation"`` (module docstring); problems it does not support
    (:func:`supports_continuation`) are solved by the multistart. A hand whose fingers
    share no joint (:func:`independent_parts`) is solved finger by finger."""
    if not supports_continuation(problem):
        return solve_multistart(problem, options)
    parts = _part_problems(problem)
    if len(parts) > 1:
        return _solve_by_parts(problem, parts, options)
    return run_starts(problem, continuation_attempt, options, "continuation")
