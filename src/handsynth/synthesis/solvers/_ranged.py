"""The design equations with joint values confined to their ranges.

:class:`RangedProblem` wraps a :class:`~handsynth.synthesis.equations._equations.DesignProblem`:
the value of a joint with a range ``[lo, hi]`` (relative to pose 1) at poses 2..m is
written ``v = c + h sin(u)`` (``c`` the centre, ``h`` the half-width) and the solver works
on ``u``. Every design the wrapped equations have is then a design within the ranges, and
the local solver cannot run off to the many exact designs that turn a joint by nearly
``pi``: a multi-start on the wrapped problem meets the in-range designs far more often
than a plain one (``docs/performance.md``). Its solutions are unpacked to the real joint
values and verified through forward kinematics like any other.

The wrapper has the interface :func:`handsynth.synthesis.solve` needs (``residual``,
``jacobian``, ``random_start``, ``project``, ``pack``, ``unpack``; the rest is the
wrapped problem's, ``topology`` and ``task`` included), so the solver chooses its method
for it as for the wrapped problem (:func:`handsynth.synthesis.resolve_method`). The
staged method builds the design problems of its parts itself and keeps them ranged
through :meth:`RangedProblem.restricted`: a part's joint values are the whole design's
values of the same joints, so each part is solved within the same ranges.

Parts hanging from the root of the whole tree (a top tight part, a finger of a palm-less
hand) have links, joint axes, bearings and fingertips that are those of the whole design
(the placement of one finger does not depend on the others), so a requirement on each
link or each bearing (``max_link_length``, ``min_link_length``, ``region``, the spacing
``joint_size``) or on the clearance of the part's own bodies (``min_clearance``: the
part's pairs of bodies are some of the whole design's) that a part's design fails is
failed by every design built on it (``part_requirements``): :meth:`RangedProblem.admits`
lets the staged method drop such a part design at once instead of combining it. The whole
design is still judged on every requirement.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from handsynth.synthesis.equations import DesignProblem, DesignVariables
from handsynth.synthesis.quality import QualityEvaluator

__all__ = ["RangedProblem", "part_requirements"]


def part_requirements(requirements: Any) -> Any:
    """The requirements on each link and each bearing alone (``max_link_length``,
    ``min_link_length``, ``region``) and on the clearance (``min_clearance``), with the
    whole design's ``joint_size``, or None when there are none.

    Joint ranges are kept by the ranged values themselves, and the smallest singular
    value is judged on the whole design only (its motion sampling depends on the whole
    hand's size).
    """
    kept = type(requirements)(
        max_link_length=requirements.max_link_length,
        min_link_length=requirements.min_link_length,
        region=requirements.region,
        min_clearance=requirements.min_clearance,
    )
    if kept.is_empty:
        return None
    # the whole design's joint size: a part's own task would give another default
    return type(requirements)(**{**kept.__dict__, "joint_size": requirements.joint_size})


class RangedProblem:
    """A design problem whose limited joint values are ``c + h sin(u)``.

    Parameters
    ----------
    problem : DesignProblem
    limits : dict of int to (float, float)
        Joint index (topology order) -> ``(lower, upper)`` of its values relative to
        pose 1 (radians or lengths), ``lower <= 0 <= upper``.
    part_requirements : DesignRequirements, optional
        Requirements on each link and each axis (:func:`part_requirements`) that the
        designs of parts hanging from the root are held to (:meth:`admits`).
    at_root : bool
        Whether this problem's tree hangs from the root of the whole tree (the whole
        problem itself: True).
    """

    def __init__(
        self,
        problem: DesignProblem,
        limits: dict[int, tuple[float, float]],
        part_requirements: Any = None,
        *,
        at_root: bool = True,
    ) -> None:
        self.problem = problem
        self.limits = dict(limits)
        self.part_requirements = part_requirements
        self.at_root = bool(at_root)
        self._evaluate: QualityEvaluator | None = None
        probe = problem.unpack(np.arange(1.0, problem.n_unknowns + 1.0))
        cols, centre, half = [], [], []
        for joint, (lo, hi) in sorted(limits.items()):
            for index in probe.values[joint, 1:]:
                cols.append(int(index) - 1)
                centre.append(0.5 * (lo + hi))
                half.append(0.5 * (hi - lo))
        self._cols = np.array(cols, dtype=np.intp)
        self._centre = np.array(centre)
        self._half = np.array(half)

    def restricted(
        self, part: DesignProblem, joints: Sequence[int], *, at_root: bool
    ) -> RangedProblem:
        """The design problem of a part of the tree with the ranges of its joints.

        ``joints``: the part's joints (its own joint order) as indices of this problem's
        joints; ``at_root``: whether the part hangs from the root of the whole tree.
        """
        limits = {n: self.limits[j] for n, j in enumerate(joints) if j in self.limits}
        return RangedProblem(part, limits, self.part_requirements, at_root=at_root)

    def with_problem(self, problem: DesignProblem) -> RangedProblem:
        """The same ranges over other equations of the same layout (a retargeted problem,
        :meth:`DesignProblem.retargeted`)."""
        other = object.__new__(RangedProblem)
        other.__dict__.update(self.__dict__)
        other.problem = problem
        return other

    def admits(self, variables: DesignVariables) -> bool:
        """Whether a design of this (part) problem can be part of a design meeting the
        requirements: False only for a part hanging from the root whose own links or
        axes fail ``part_requirements``."""
        if self.part_requirements is None or not self.at_root:
            return True
        if self._evaluate is None:
            self._evaluate = QualityEvaluator(self.problem.topology, self.problem.task)
        quality = self._evaluate(variables, self.part_requirements, singular_values=False)
        return quality.meets_requirements

    def __getattr__(self, name: str) -> Any:
        return getattr(self.problem, name)

    def real(self, x: np.ndarray) -> np.ndarray:
        """The wrapped problem's unknowns of ``x`` (..., n): every limited value
        ``c + h sin(u)``, the others as they are (a copy; stacks of ``x`` alike)."""
        y = np.array(x, dtype=float)
        y[..., self._cols] = self._centre + self._half * np.sin(y[..., self._cols])
        return y

    def chained(self, jac: np.ndarray, x: np.ndarray) -> np.ndarray:
        """``jac`` (..., r, n), the wrapped problem's Jacobian at ``real(x)``, as the
        Jacobian with respect to ``x`` (..., n): the limited columns times ``h cos(u)``,
        in place (the chain rule through ``c + h sin(u)``)."""
        factor = self._half * np.cos(np.asarray(x, dtype=float)[..., self._cols])
        jac[..., :, self._cols] *= factor[..., None, :]
        return jac

    def residual(self, x: np.ndarray) -> np.ndarray:
        """Residual of the design equations at the real values of ``x``."""
        return self.problem.residual(self.real(x))

    def jacobian(self, x: np.ndarray) -> np.ndarray:
        """Jacobian with respect to ``x`` (the chain rule through ``c + h sin(u)``)."""
        return self.chained(self.problem.jacobian(self.real(x)), x)

    def unpack(self, x: np.ndarray) -> DesignVariables:
        """The design with its real joint values."""
        return self.problem.unpack(self.real(x))

    def pack(self, variables: DesignVariables) -> np.ndarray:
        """``x`` of a design (values outside their range are clipped to it)."""
        x = self.problem.pack(variables)
        ratio = (x[self._cols] - self._centre) / np.where(self._half > 0, self._half, 1.0)
        x[self._cols] = np.arcsin(np.clip(ratio, -1.0, 1.0))
        return x

    def project(self, x: np.ndarray) -> np.ndarray:
        """The wrapped problem's projection (axes onto the quadric, angles wrapped): the
        ``u`` of a revolute value may be wrapped too, ``sin`` has period ``2 pi``."""
        return self.problem.project(x)

    def random_start(self, rng: np.random.Generator) -> np.ndarray:
        """The wrapped problem's start, with every limited value's ``u`` uniform in
        ``(-pi, pi)`` (drawn from the same generator)."""
        x = self.problem.random_start(rng)
        x[self._cols] = rng.uniform(-np.pi, np.pi, size=len(self._cols))
        return x
