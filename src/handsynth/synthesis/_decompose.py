"""Staged dimensional synthesis: solving the design equations of a tree part by part.

Structure of the equations
--------------------------
The equations of a fingertip involve only the joints on its branch, so for a set ``S``
of fingertips joined to the root, the equations of ``S`` involve only the joints of the
subgraph ``E_S`` (the union of their branches). Count, for a subgraph with ``b'``
fingertips, the parameters ``W = sum over its joints of (Ds + (m-1) Dj)`` (R: ``Ds = 4``,
P: ``Ds = 2``; ``Dj = 1``; the Plücker constraints taken off) against the conditions
``C = 6 b' (m-1)``, ``m`` the task's number of conditions (poses + velocity states +
acceleration states). The subgraph is *tight* when ``W = C`` (its own ``m`` of
:func:`handsynth.topology._solvability.subgraph_positions` equals the task's): a square
subsystem that can be solved alone.

Once the joints of a tight part are known (axes at the reference pose, values at every
pose, rates, accelerations), every other edge belongs to a subtree hanging from a
vertex ``v`` of the known part (or from the root). With ``W_k`` the displacement at pose
``k`` of the known chain from the root to ``v`` (``W_1`` = identity, joint values are 0
at pose 1), a fingertip of the hanging subtree satisfies ``W_k U_k = P_k P_1^-1``, ``U_k``
the product of the subtree's own exponentials, axes in the fixed frame at the reference
pose. So the subtree is an ordinary design problem for the *piece task*
(:func:`piece_task`)

- poses ``P'_k = W_k^-1 P_k`` (pose 1 unchanged),
- twists ``V' = Ad(W_k^-1) (V - V_known)``, ``V_known`` the twist of the known chain with
  its rates at that velocity state,
- accelerations ``A' = Ad(W_k^-1) (A - A_known - [V_known, V])``, ``A_known`` the
  acceleration of the known chain (the cross terms ``rate_h rate_j [S_h, S_j]`` with
  ``h`` on the known chain and ``j`` in the piece add up to ``[V_known, V - V_known]``).

Squareness of the pieces: with ``f = W - C`` additive over edges and fingertips,
``f(whole) = f(S) + sum f(piece)``; ``S`` plus one piece is again a root subset, so in a
solvable tree ``f(S) + f(piece) >= 0``; with ``f(S) = 0`` and ``f(whole) = 0`` every
piece has ``f = 0``. :func:`decomposition` recurses into every piece (a piece may have
tight parts of its own).

The staged solver
-----------------
:func:`solve_staged` solves the smallest tight part first by multi-start
Levenberg-Marquardt, then for each of its distinct solutions the pieces, each with a
budget of consecutive failed starts (a solution of the tight part may leave a piece
without a real solution: then the next solution of the tight part is taken). Every
assembled design is polished on the full :class:`DesignProblem`, verified by
:func:`handsynth.synthesis._verify.verify` below ``1e-9`` and deduplicated like any
solution of :func:`handsynth.synthesis._solve.solve`. Every random number comes from a
generator seeded by the seed, the stage and the start, so a seed gives the same result
(except where the time limit cuts a run short).
"""

from __future__ import annotations

import itertools
import time
from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from handsynth.kinematics._dual_quaternion import dq_conjugate, dq_multiply, dq_sandwich, pure_dq
from handsynth.kinematics._forward import HandKinematics
from handsynth.kinematics._lines import line_bracket
from handsynth.synthesis._dedup import DEFAULT_TOLERANCE, DistinctDesigns
from handsynth.synthesis._equations import DesignProblem, DesignVariables
from handsynth.synthesis._task import AccelerationState, Task, VelocityState
from handsynth.topology import Topology
from handsynth.topology._notation import format_topology
from handsynth.topology._solvability import (
    END_EFFECTOR_DOF,
    JOINT_VARIABLES,
    STRUCTURAL_PARAMETERS,
)

__all__ = [
    "PIECE_BUDGET",
    "Stage",
    "decomposition",
    "describe_decomposition",
    "has_decomposition",
    "piece_task",
    "solve_staged",
]

PIECE_BUDGET = 60
"""Consecutive failed starts after which a piece (or a tight part below the top) is given
up for the current solution of the part it hangs from."""

_STAGE_SALT = 0x57A6ED

#: Most fingertips of a stage for which tight subsets are searched (2^b subsets).
_SUBSET_LIMIT = 16


# -- the decomposition -------------------------------------------------------------------


@dataclass(frozen=True)
class Stage:
    """One part of a staged solve: a subtree and how it is split.

    Attributes
    ----------
    topology : Topology
        The part as an (unreduced) topology rooted at the vertex it hangs from; its
        edges are :attr:`edges` renumbered ``1..len`` in increasing order.
    edges : tuple of int
        Its edges, numbered as in the topology :func:`decomposition` was given.
    vertex : int
        The vertex it hangs from (``0`` the root, ``k`` the far end of edge ``k``), same
        numbering.
    fingertips : tuple of int
        0-based indices of its fingertips in the original topology's fingertip order.
    parameters : int
        ``sum (Ds + (m-1) Dj)`` over its joints.
    conditions : int
        ``6 b' (m-1)``.
    core : Stage or None
        The tight part solved first (None: the part is solved whole).
    pieces : tuple of Stage
        The subtrees hanging from the core (or from this part's own root), solved for
        each solution of the core, in this order.
    """

    topology: Topology
    edges: tuple[int, ...]
    vertex: int
    fingertips: tuple[int, ...]
    parameters: int
    conditions: int
    core: Stage | None = None
    pieces: tuple[Stage, ...] = ()

    @property
    def notation(self) -> str:
        """The part's notation (e.g. ``2R-(R-(2R,2R,2R))``)."""
        return format_topology(self.topology)

    @property
    def is_split(self) -> bool:
        """Whether the part is solved in stages (it has a tight proper part)."""
        return self.core is not None


def _joint_weight(types: str, alpha_1: int) -> int:
    return sum(STRUCTURAL_PARAMETERS[t] + alpha_1 * JOINT_VARIABLES[t] for t in types)


def decomposition(topology: Topology, task_m: int) -> Stage:
    """The stage tree of ``topology`` for a task with ``task_m`` conditions.

    Parameters
    ----------
    topology : Topology
    task_m : int
        The task's ``m`` (poses + velocity states + acceleration states).

    Returns
    -------
    Stage
        The whole tree; ``core`` is its smallest tight proper root subset (fewest
        parameters, then fewest fingertips, then the lowest fingertip numbers) and
        ``pieces`` the subtrees hanging from it, each decomposed again. A tree without a
        tight proper root subset (or that is not square) is one stage (``core`` None).
    """
    m1 = int(task_m) - 1
    tips = tuple(range(topology.n_fingertips))
    edges = tuple(range(1, topology.n_edges + 1))
    return _decompose(topology, edges, 0, tips, m1)


def _decompose(
    topology: Topology,
    edges: tuple[int, ...],
    vertex: int,
    tips: tuple[int, ...],
    m1: int,
) -> Stage:
    """Decompose a part (``topology`` its local form; ``edges``/``vertex``/``tips`` original)."""
    weights = {k: _joint_weight(topology.joints[k - 1], m1) for k in range(1, topology.n_edges + 1)}
    alpha = END_EFFECTOR_DOF * m1
    branches = topology.branches
    b = len(branches)
    total = sum(weights.values())
    whole = Stage(topology, edges, vertex, tips, total, alpha * b)
    if m1 < 1 or b < 2 or b > _SUBSET_LIMIT or total != alpha * b:
        return whole
    best: tuple[tuple[int, int, tuple[int, ...]], frozenset[int]] | None = None
    for size in range(1, b):
        for subset in itertools.combinations(range(b), size):
            sub_edges = frozenset(k for i in subset for k in branches[i])
            w = sum(weights[k] for k in sub_edges)
            if w != alpha * size:
                continue
            key = (w, size, subset)
            if best is None or key < best[0]:
                best = (key, sub_edges)
    if best is None:
        return whole
    (w, _, subset), core_edges = best
    core_top, _ = topology.induced(core_edges, root=0)
    core = Stage(
        core_top,
        tuple(edges[k - 1] for k in sorted(core_edges)),
        vertex,
        tuple(tips[i] for i in subset),
        w,
        alpha * len(subset),
    )
    pieces = []
    leaf_index = {leaf: i for i, leaf in enumerate(topology.fingertips)}
    for c in range(1, topology.n_edges + 1):
        parent = topology.parents[c - 1]
        if c in core_edges or not (parent == 0 or parent in core_edges):
            continue
        piece_edges = (c, *topology.subtree_edges(c))
        piece_top, kept = topology.induced(piece_edges, root=parent)
        piece_tips = tuple(tips[leaf_index[k]] for k in kept if k in leaf_index)
        orig_vertex = vertex if parent == 0 else edges[parent - 1]
        pieces.append(
            _decompose(piece_top, tuple(edges[k - 1] for k in kept), orig_vertex, piece_tips, m1)
        )
    if any(p.parameters < p.conditions for p in pieces):
        return whole  # a piece is overconstrained: the tree is not solvable this way
    pieces.sort(key=lambda p: (p.parameters, p.edges))
    return Stage(topology, edges, vertex, tips, total, alpha * b, core, tuple(pieces))


def has_decomposition(topology: Topology, task_m: int) -> bool:
    """Whether the tree has a tight proper root subset for ``task_m`` conditions."""
    return decomposition(topology, task_m).is_split


def describe_decomposition(topology: Topology, task_m: int) -> list[str]:
    """The stage tree as text lines, in solving order, one line per part.

    Each line gives the part's notation, its edges, the vertex it hangs from, its
    fingertips (edge numbers) and its size (conditions x parameters, Plücker
    constraints taken off).
    """
    stage = decomposition(topology, task_m)
    lines = [
        f"{format_topology(topology)} for m = {task_m}: "
        f"{stage.conditions} conditions, {stage.parameters} parameters"
    ]
    if not stage.is_split:
        lines.append("  no tight proper part: solved whole")
        return lines
    counter = itertools.count(1)
    _describe(stage, topology, lines, counter, depth=1)
    return lines


def _describe(
    stage: Stage, topology: Topology, lines: list[str], counter: Iterator[int], depth: int
) -> None:
    pad = "  " * depth
    leaves = topology.fingertips

    def text(part: Stage, what: str) -> str:
        where = (
            "the root" if part.vertex == 0 else f"vertex {part.vertex} (end of edge {part.vertex})"
        )
        tips = ", ".join(str(leaves[i]) for i in part.fingertips)
        return (
            f"{pad}{next(counter)}. {what} {part.notation}: edges "
            f"{', '.join(map(str, part.edges))}, from {where}, fingertips {tips}; "
            f"{part.conditions} x {part.parameters}"
        )

    assert stage.core is not None
    lines.append(text(stage.core, "tight part"))
    for piece in stage.pieces:
        if piece.is_split:
            lines.append(text(piece, "piece, in stages"))
            _describe(piece, topology, lines, counter, depth + 1)
        else:
            lines.append(text(piece, "piece"))


# -- piece tasks -------------------------------------------------------------------------


def _subtask(
    task: Task,
    fingertips: Sequence[int],
    edges: Sequence[int | None] | None,
    displacements: np.ndarray | None = None,
    twists: np.ndarray | None = None,
    accelerations: np.ndarray | None = None,
) -> Task:
    """The task of some fingertips, seen through a known chain (identity when None)."""
    idx = np.asarray(fingertips, dtype=np.intp)
    poses = np.array(task.poses[idx])
    if displacements is not None:
        inv = dq_conjugate(displacements)  # (m, 8)
        poses = dq_multiply(inv[None], poses)

    def moved_back(pose: int, vec: np.ndarray) -> np.ndarray:
        if displacements is None:
            return vec
        moved = dq_sandwich(dq_conjugate(displacements[pose]), pure_dq(vec))
        return np.concatenate([moved[..., 1:4], moved[..., 5:8]], axis=-1)

    vstates = []
    for r, vs in enumerate(task.velocity_states):
        v = np.array(vs.twists[idx])
        if twists is not None:
            v = v - twists[r]
        vstates.append(VelocityState(vs.pose, moved_back(vs.pose, v)))
    astates = []
    for s, acc in enumerate(task.acceleration_states):
        a = np.array(acc.accelerations[idx])
        r = acc.velocity
        if twists is not None and accelerations is not None:
            v = np.array(task.velocity_states[r].twists[idx])
            known = np.broadcast_to(twists[r], v.shape)
            a = a - accelerations[s] - line_bracket(known, v)
        astates.append(AccelerationState(r, moved_back(task.velocity_states[r].pose, a)))
    names = tuple(task.names[i] for i in idx)
    return Task(
        names=names,
        edges=tuple(edges) if edges is not None else (None,) * len(names),
        poses=poses,
        velocity_states=tuple(vstates),
        acceleration_states=tuple(astates),
    )


def prefix_motion(
    topology: Topology, design: DesignVariables, vertex: int, task: Task
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Motion of the known chain from the root to ``vertex`` of ``topology``.

    Parameters
    ----------
    topology : Topology
        The tree the design belongs to (its joints: edge by edge, root side first).
    design : DesignVariables
        Axes (n, 6), values (n, m), rates (n, n_v), accelerations (n, n_a).
    vertex : int
        ``0`` (the root) or the far end of edge ``vertex``.
    task : Task
        For the poses of the velocity states and the velocity state of each
        acceleration state.

    Returns
    -------
    displacements : ndarray, shape (m, 8)
        ``W_k``, the chain's displacement at every pose (identity at the root).
    twists : ndarray, shape (n_v, 6)
        The chain's twist with its rates at every velocity state.
    accelerations : ndarray, shape (n_a, 6)
        The chain's acceleration at every acceleration state.
    """
    m = design.values.shape[1]
    nv, na = task.n_velocity_states, task.n_acceleration_states
    w = np.zeros((m, 8))
    w[:, 0] = 1.0
    twists, accs = np.zeros((nv, 6)), np.zeros((na, 6))
    if vertex == 0:
        return w, twists, accs
    kin = HandKinematics(topology)
    path = [j for j in range(kin.n_joints) if kin.joint_edge[j] in topology.path_to_root(vertex)]
    axes, values = design.axes, design.values
    w = kin.joint_displacements(axes, values.T)[:, path[-1]]
    for r, vs in enumerate(task.velocity_states):
        moved = kin.moved_twists(axes, values[:, vs.pose])[path]
        twists[r] = design.rates[path, r] @ moved
    for s, acc in enumerate(task.acceleration_states):
        r = acc.velocity
        moved = kin.moved_twists(axes, values[:, task.velocity_states[r].pose])[path]
        weighted = design.rates[path, r, None] * moved
        before = np.cumsum(weighted, axis=0) - weighted
        accs[s] = design.accelerations[path, s] @ moved + line_bracket(before, weighted).sum(0)
    return w, twists, accs


def piece_task(
    topology: Topology,
    design: DesignVariables,
    vertex: int,
    task: Task,
    fingertips: Sequence[int],
    *,
    edges: Sequence[int | None] | None = None,
) -> Task:
    """The task of a subtree hanging from ``vertex`` of a known part.

    Parameters
    ----------
    topology : Topology
        The known part (a tree rooted where the task's frame is fixed).
    design : DesignVariables
        Its design: axes (n, 6) at the reference pose, values (n, m), rates, accelerations.
    vertex : int
        The vertex of ``topology`` the subtree hangs from (``0`` the root).
    task : Task
        The task the fingertips come from (fixed frame).
    fingertips : sequence of int
        0-based indices into ``task``'s fingertips: the subtree's fingertips, in its order.
    edges : sequence, optional
        Leaf edges of the subtree for the new task's ``edges`` (default: None each).

    Returns
    -------
    Task
        Poses ``W_k^-1 P_k`` (pose 1 unchanged), twists ``Ad(W_k^-1)(V - V_known)`` and
        accelerations ``Ad(W_k^-1)(A - A_known - [V_known, V])`` (module docstring); the
        subtree's own forward kinematics, axes in the fixed frame at the reference pose,
        must reproduce it.
    """
    w, twists, accs = prefix_motion(topology, design, vertex, task)
    return _subtask(task, fingertips, edges, w, twists, accs)


# -- the staged solver ---------------------------------------------------------------------


def _joint_slices(topology: Topology) -> dict[int, list[int]]:
    """Edge number -> its joints (indices in the topology's joint order)."""
    out, j = {}, 0
    for e, types in enumerate(topology.joints, start=1):
        out[e] = list(range(j, j + len(types)))
        j += len(types)
    return out


def _joint_map(parent: Stage, child: Stage) -> np.ndarray:
    """Indices in ``parent``'s joint order of ``child``'s joints, in ``child``'s order."""
    local = {orig: n for n, orig in enumerate(parent.edges, start=1)}
    slices = _joint_slices(parent.topology)
    return np.array([j for orig in child.edges for j in slices[local[orig]]], dtype=np.intp)


def _restrict(variables: DesignVariables, joints: np.ndarray) -> DesignVariables:
    return DesignVariables(
        axes=variables.axes[joints],
        values=variables.values[joints],
        rates=variables.rates[joints],
        accelerations=variables.accelerations[joints],
    )


@dataclass
class _Context:
    seed: int
    deadline: float
    budget: int
    dedup_tolerance: float
    n_starts: int = 0  # LM starts of every stage
    progress: Any = None
    n_found: int = 0
    best_residual: float = float("inf")

    def report(self) -> None:
        """Show the starts run and the best verified residual on the progress bar."""
        if self.progress is not None:
            self.progress.set(
                self.n_found,
                postfix=f"starts {self.n_starts}, best residual {self.best_residual:.1e}",
            )


class _Leaf:
    """Distinct verified solutions of one part, one call of :meth:`next` at a time."""

    def __init__(
        self,
        problem: DesignProblem,
        generator: Callable[[int], np.random.Generator],
        ctx: _Context,
        *,
        first_start: int = 0,
        budget: int | None = None,
        max_starts: int | None = None,
    ) -> None:
        from handsynth.synthesis._solve import _revolute_mask, _verifier

        self.problem = problem
        self.generator = generator
        self.ctx = ctx
        self.start = first_start
        self.n_starts = 0
        self.budget = budget
        self.max_starts = max_starts
        self.best_residual = float("inf")
        self.exhausted = False
        self.verify = _verifier(problem)
        self.distinct = DistinctDesigns(
            _revolute_mask(problem, problem.n_joints),
            canonical=problem.canonical,
            tolerance=ctx.dedup_tolerance,
        )

    def next(self) -> tuple[DesignVariables, int] | None:
        from handsynth.synthesis._solve import METHODS, VERIFY_TOLERANCE, polish

        attempt_function = METHODS["multistart"]
        failures = 0
        while not self.exhausted:
            if time.monotonic() > self.ctx.deadline:
                return None
            if (self.max_starts is not None and self.n_starts >= self.max_starts) or (
                self.budget is not None and failures >= self.budget
            ):
                self.exhausted = True
                return None
            start = self.start
            attempt = attempt_function(self.problem, self.generator(start), self.ctx.deadline)
            self.start += 1
            self.n_starts += 1
            self.ctx.n_starts += 1
            self.best_residual = min(self.best_residual, attempt.best_residual)
            self.ctx.report()
            for candidate in attempt.candidates:
                x, residual = polish(self.problem, candidate, self.verify)
                if residual >= VERIFY_TOLERANCE:
                    continue
                variables = self.problem.unpack(x)
                if self.distinct.add(variables):
                    return variables, start
            failures += 1
        return None


class _Node:
    """Solutions of a part in stages: its core, then its pieces for each core solution."""

    def __init__(
        self,
        stage: Stage,
        problem: DesignProblem,
        path: tuple[int, ...],
        ctx: _Context,
        *,
        first_start: int = 0,
        top: bool = False,
        max_starts: int | None = None,
    ) -> None:
        self.stage = stage
        self.problem = problem
        self.path = path
        self.ctx = ctx
        self.leaf: _Leaf | None = None
        self.core: _Node | None = None
        if stage.core is None:
            if top:
                from handsynth.synthesis._multistart import start_generator

                generator = lambda start: start_generator(ctx.seed, start)  # noqa: E731
            else:
                key = [ctx.seed, *path]
                generator = lambda start: np.random.default_rng(  # noqa: E731
                    np.random.SeedSequence([*key, start], spawn_key=(_STAGE_SALT,))
                )
            self.leaf = _Leaf(
                problem,
                generator,
                ctx,
                first_start=first_start,
                budget=None if top else ctx.budget,
                max_starts=max_starts,
            )
            return
        core = stage.core
        self.core_joints = _joint_map(stage, core)
        local_tips = [stage.fingertips.index(i) for i in core.fingertips]
        core_task = _subtask(problem.task, local_tips, core.topology.fingertips)
        self.core = _Node(
            core,
            DesignProblem(core.topology, core_task),
            (*path, 0),
            ctx,
            first_start=first_start,
            top=top,
            max_starts=max_starts,
        )
        self.piece_joints = [_joint_map(stage, p) for p in stage.pieces]
        self.n_cores = 0
        self._combos: Iterator[tuple[DesignVariables, int]] | None = None

    @property
    def best_residual(self) -> float:
        if self.leaf is not None:
            return self.leaf.best_residual
        assert self.core is not None
        return self.core.best_residual

    def next(self) -> tuple[DesignVariables, int] | None:
        """The next design of this part and the start of the top core it rests on."""
        if self.leaf is not None:
            return self.leaf.next()
        assert self.core is not None
        while True:
            if self._combos is None:
                found = self.core.next()
                if found is None:
                    return None
                self._combos = self._assemblies(*found)
                self.n_cores += 1
            item = next(self._combos, None)
            if item is not None:
                return item
            self._combos = None

    def _piece_nodes(self, core_design: DesignVariables) -> list[_Node]:
        stage = self.stage
        assert stage.core is not None
        local_vertex = {orig: n for n, orig in enumerate(stage.core.edges, start=1)}
        nodes = []
        for p, piece in enumerate(stage.pieces):
            vertex = 0 if piece.vertex == stage.vertex else local_vertex[piece.vertex]
            tips = [stage.fingertips.index(i) for i in piece.fingertips]
            task = piece_task(
                stage.core.topology,
                core_design,
                vertex,
                self.problem.task,
                tips,
                edges=piece.topology.fingertips,
            )
            nodes.append(
                _Node(
                    piece,
                    DesignProblem(piece.topology, task),
                    (*self.path, 1 + p, self.n_cores),
                    self.ctx,
                )
            )
        return nodes

    def _assemble(
        self, core_design: DesignVariables, parts: Sequence[DesignVariables]
    ) -> DesignVariables:
        pr = self.problem
        n, m = pr.n_joints, pr.n_poses
        axes = np.zeros((n, 6))
        values = np.zeros((n, m))
        rates = np.zeros((n, pr.n_velocity_states))
        accs = np.zeros((n, pr.n_acceleration_states))
        for joints, part in zip(
            [self.core_joints, *self.piece_joints], [core_design, *parts], strict=True
        ):
            axes[joints] = part.axes
            values[joints] = part.values
            rates[joints] = part.rates
            accs[joints] = part.accelerations
        return DesignVariables(axes, values, rates, accs)

    def _assemblies(
        self, core_design: DesignVariables, start: int
    ) -> Iterator[tuple[DesignVariables, int]]:
        """Designs from one core solution: piece solutions combined shell by shell.

        Shell ``s`` holds the combinations whose largest piece-solution index is ``s``;
        a piece's next solution is asked for only when a shell needs it.
        """
        nodes = self._piece_nodes(core_design)
        lists: list[list[DesignVariables]] = [[] for _ in nodes]
        done = [False] * len(nodes)

        def have(p: int, i: int) -> bool:
            while len(lists[p]) <= i and not done[p]:
                found = nodes[p].next()
                if found is None:
                    done[p] = True
                else:
                    lists[p].append(found[0])
            return i < len(lists[p])

        for p in range(len(nodes)):
            if not have(p, 0):
                return
        yield self._assemble(core_design, [lst[0] for lst in lists]), start
        shell = 1
        while True:
            grown = [have(p, shell) for p in range(len(nodes))]
            if not any(grown):
                return
            ranges = [range(min(len(lst), shell + 1)) for lst in lists]
            for combo in itertools.product(*ranges):
                if max(combo) == shell:
                    parts = [lists[p][i] for p, i in enumerate(combo)]
                    yield self._assemble(core_design, parts), start
            shell += 1


def solve_staged(
    problem: Any,
    *,
    n_solutions: int = 1,
    time_limit: float = 60.0,
    seed: int = 0,
    callback: Callable[[Any], object] | None = None,
    known: Iterable[Any] = (),
    first_start: int = 0,
    progress: Any = None,
    max_starts: int | None = None,
    dedup_tolerance: float = DEFAULT_TOLERANCE,
    budget: int = PIECE_BUDGET,
) -> Any:
    """Find ``n_solutions`` new distinct verified solutions, solving the tree in stages.

    Parameters and result as :func:`handsynth.synthesis._solve.solve` (a
    ``SolveResult``). The stages are :func:`decomposition` of the problem's topology for
    its task's ``m``; without a tight proper part this is exactly ``solve(...,
    method="multistart")`` (and its result says so).

    Starts: ``first_start``, ``n_starts``, ``max_starts`` and every solution's ``start``
    count the starts of the first tight part (the outermost loop); a resumed run with
    ``first_start = first_start + n_starts`` goes on with new solutions of that part.
    ``budget``: consecutive failed starts after which a piece is given up for the
    current solution of the part it hangs from.
    """
    from handsynth.synthesis._lm import single_threaded_blas
    from handsynth.synthesis._solve import (
        VERIFY_TOLERANCE,
        Solution,
        _result,
        _revolute_mask,
        _solve,
        _verifier,
        check_run_arguments,
        polish,
    )

    topology = getattr(problem, "topology", None)
    task = getattr(problem, "task", None)
    stage = (
        decomposition(topology, task.n_conditions)
        if topology is not None and task is not None
        else None
    )
    if stage is None or not stage.is_split:
        with single_threaded_blas():
            return _solve(
                problem,
                "multistart",
                n_solutions,
                time_limit,
                seed,
                callback,
                known,
                first_start,
                progress,
                max_starts,
                dedup_tolerance,
            )
    check_run_arguments(n_solutions, time_limit, first_start)
    started = time.monotonic()
    ctx = _Context(
        seed, started + float(time_limit), int(budget), dedup_tolerance, progress=progress
    )
    verify = _verifier(problem)
    distinct = DistinctDesigns(
        _revolute_mask(problem, problem.n_joints),
        canonical=problem.canonical,
        tolerance=dedup_tolerance,
        known=known,
    )
    solutions: list[Any] = []
    best_residual = float("inf")
    with single_threaded_blas():
        root = _Node(
            stage, problem, (), ctx, first_start=first_start, top=True, max_starts=max_starts
        )
        top = root
        while top.core is not None:
            top = top.core
        while len(solutions) < n_solutions:
            found = root.next()
            if found is None:
                break
            design, start = found
            x, residual = polish(problem, problem.pack(design), verify)
            best_residual = min(best_residual, residual)
            ctx.best_residual = best_residual
            if residual >= VERIFY_TOLERANCE:
                continue
            variables = problem.unpack(x)
            if not distinct.add(variables):
                continue
            solution = Solution(variables, residual, time.monotonic() - started, start)
            solutions.append(solution)
            if callback is not None:
                callback(solution)
            ctx.n_found = len(solutions)
            ctx.best_residual = best_residual
            ctx.report()
    assert top.leaf is not None
    n_starts = top.leaf.n_starts
    if not solutions:
        best_residual = min(best_residual, root.best_residual)
    elapsed = time.monotonic() - started
    result = _result(solutions, best_residual, n_starts, elapsed, n_solutions, "staged", max_starts)
    tried = root.n_cores if root.core is not None else 0
    detail = (
        f"; in stages: {n_starts} starts of the tight part {stage.core.notation}, "
        f"{tried} of its solutions tried, {ctx.n_starts} starts in all"
    )
    return replace(result, message=result.message + detail)
