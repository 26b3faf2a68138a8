""":func:`design_pipeline`, the pipeline's steps in order.

Each step is a function of its own; the steps are those of the module docstring of
:mod:`handsynth.pipeline`."""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from handsynth._bars import atlas_bar, solver_bar
from handsynth.errors import InputError
from handsynth.files import write_text
from handsynth.numbers import check_seed
from handsynth.pipeline._choice import (
    Plan,
    as_requirement,
    check_arguments,
    check_max_topologies,
    choose,
    placeable,
    plan_runs,
)
from handsynth.pipeline._deliverables import copy_text, deliverables, write_json
from handsynth.pipeline._examples import load_example
from handsynth.pipeline._report import INFO_CONTACT, AssignmentRun, PipelineReport
from handsynth.pipeline._rerun import earlier_run, rerun_note, resumed_assignment, solutions_text
from handsynth.synthesis import (
    Design,
    DesignRequirements,
    Solver,
    SynthesisReport,
    Task,
    check_family_method,
    inner_contact_count,
    load_task,
    representatives,
    synthesize,
)
from handsynth.topology import (
    AtlasResult,
    CheckResult,
    MobilityRequirement,
    Topology,
    canonical_form,
    check_topology,
    format_atlas,
    format_topology,
    parse_topology,
    shares_links,
    type_synthesis,
)
from handsynth.workflow import first_per_tree, leaf_kinds


def design_pipeline(
    task: Task | str | Path | None = None,
    *,
    topology: Topology | str | None = None,
    edges: int | str | Sequence[int] = "1-9",
    mode: str = "complete",
    rank_by: str | Sequence[str] = ("edges", "palms", "even"),
    requirement: MobilityRequirement | int | Sequence[int] | None = None,
    all_assignments: bool = False,
    max_topologies: int = 3,
    n_solutions: int = 3,
    time_limit: float = 60.0,
    seed: int = 0,
    method: str = "default",
    output_dir: str | Path = "results",
    resume: bool = False,
    progress: bool = True,
    design_requirements: DesignRequirements | None = None,
    family_method: str = "slsqp",
    overwrite: bool = False,
    solver: Solver | None = None,
) -> PipelineReport:
    """Run type synthesis, choice, assignment, dimensional synthesis and the exports.

    Parameters
    ----------
    task : Task, str, Path or None
        The task or its file; ``None`` runs on the bundled hand example
        (:func:`example_path`).
    topology : Topology, str or None
        The hand to design; ``None`` takes the first topology of the atlas ranked by
        ``rank_by`` among those that meet ``requirement``, and the next ranked ones (up
        to ``max_topologies`` in all) while none of their assignments solves.
    edges : int, "LO-HI" or (lo, hi)
        Edge range of the atlas.
    mode : {"complete", "paper"}
        Enumeration mode of the atlas.
    rank_by : str or sequence of str
        Rank keys (see :func:`handsynth.topology.rank`) used to pick a topology.
    requirement : MobilityRequirement, int, sequence of int or None
        Mobility the chosen topology must give the grasped object, as ``handsynth atlas``
        takes it; a contact type alone (``3``, or one value per fingertip) asks for the
        default conditions. ``None`` (the default) chooses by the ranking alone; the mobility
        figures are then given for point contacts (:data:`INFO_CONTACT`), for
        information.
    all_assignments : bool
        Solve every distinct fingertip assignment, not only until one solves.
    max_topologies : int
        Ranked topologies tried at most when none was named (at least 1).
    n_solutions, time_limit, seed, method
        Passed to :func:`handsynth.synthesis.synthesize` for every assignment tried
        (``time_limit`` is per assignment).
    output_dir : str or Path
        Folder for every file written (created if needed).
    resume : bool
        Continue the synthesis of an earlier run in the same folder (its assignment).
        Without it, a rerun with the same task and options continues it too (module
        docstring).
    overwrite : bool
        Replace the design files of an earlier run that hold solutions (see
        :func:`handsynth.synthesis.synthesize`; without it or ``resume``, those of
        another task, topology or option are refused, before the atlas is written).
    progress : bool
        Progress bars (tqdm) of the atlas and the synthesis on standard error (drawn
        only when it is a terminal).
    design_requirements : DesignRequirements, optional
        Design requirements (joint ranges, link lengths, region, conditioning, what to
        minimize; over the task file's ``[design]`` table) and
    family_method
        are passed to :func:`handsynth.synthesis.synthesize` as ``requirements`` and
        ``family_method``.
    solver : callable, optional
        In place of :func:`handsynth.synthesis.solve`, passed to
        :func:`~handsynth.synthesis.synthesize` (a test's stand-in).

    Raises
    ------
    InputError, TaskError, TopologyError
        Bad arguments, all found before any work is done or any file written.
    """
    task = load_example() if task is None else task
    task = task if isinstance(task, Task) else load_task(task)
    named = parse_topology(topology) if isinstance(topology, str) else topology
    planned = None  # the task the contact assignment reads (links made vertices on a named tree)
    if any(task.links) and named is not None:
        named, planned = task.with_contact_links(named)
    requirement = as_requirement(requirement)
    out = Path(output_dir)
    check_arguments(task, named, requirement, rank_by, n_solutions, time_limit, method, out)
    check_max_topologies(max_topologies)
    check_family_method(family_method)
    check_seed(seed)
    settings = {"seed": seed, "method": method, "n_solutions": n_solutions}
    rerun = _rerun(out, task, named, design_requirements, settings, time_limit, resume, overwrite)
    resume = resume or rerun is not None  # a rerun continues: re-verified and kept

    atlas = _atlas(task, named, edges, mode, requirement, progress)
    candidates, reason, in_atlas = _candidates(
        task, named, atlas, requirement, rank_by, max_topologies
    )
    plans, ranked_as = plan_runs(task, candidates, task.n_conditions, pinned=planned)
    files: dict[str, Path] = {"design": out / "design.json", "equations": out / "equations.txt"}
    if resume and files["design"].exists():
        plans = _resumed_first(plans, files["design"], task, rerun)

    inputs = [("task file", task.source)] if task.source else []
    out.mkdir(parents=True, exist_ok=True)
    files["atlas"] = out / "atlas.json"
    write_text(files["atlas"], format_atlas(atlas, "json"), inputs=inputs)
    files["check"] = out / "check.json"
    options = dict(progress=progress, n_solutions=n_solutions, time_limit=time_limit, seed=seed)
    options.update(method=method, resume=resume, requirements=design_requirements)
    options.update(family_method=family_method, overwrite=overwrite, solver=solver)
    runner = _Runner(task, out, files, inputs, requirement, all_assignments, rerun, options)
    runs, checks, notes = runner.run(plans)
    chosen = _Chosen(atlas, requirement, candidates, reason, in_atlas, ranked_as)
    return _report(task, chosen, plans, runs, checks, notes, files, inputs)


@dataclass(frozen=True)
class _Chosen:
    """The atlas and the choice of topology made from it, before any synthesis."""

    atlas: AtlasResult
    requirement: MobilityRequirement | None
    candidates: list[Topology]
    reason: str
    in_atlas: bool
    #: The tree of every plan -> the rank of the candidate it comes from (0: the first).
    ranked_as: dict[Topology, int]


def _report(
    task: Task,
    chosen: _Chosen,
    plans: Sequence[Plan],
    runs: list[AssignmentRun],
    checks: list[CheckResult],
    notes: list[str],
    files: dict[str, Path],
    inputs: list[tuple[str, Any]],
) -> PipelineReport:
    """The run kept (the first that solved, else the last), its files in place, the
    deliverables and ``summary.txt`` written."""
    out = files["design"].parent
    reason, in_atlas = chosen.reason, chosen.in_atlas
    chosen_run = next((k for k, r in enumerate(runs) if r.solved), len(runs) - 1)
    kept = runs[chosen_run]
    check = checks[[p[0] for p in plans].index(kept.topology)]
    write_json(files["check"], check.to_dict(), inputs)
    if chosen.ranked_as[kept.topology] != 0:
        reason += (
            f"; the ranked topologies before it found no solution, so "
            f"{format_topology(kept.topology)}, ranked {chosen.ranked_as[kept.topology] + 1}, "
            "is designed"
        )
        in_atlas = True
    _keep_files(runs, chosen_run, out, files, inputs)
    report = PipelineReport(
        task=task,
        atlas=chosen.atlas,
        topology=kept.topology,
        in_atlas=in_atlas,
        reason=reason,
        requirement=chosen.requirement,
        check=check,
        runs=tuple(runs),
        chosen_run=chosen_run,
        notes=tuple(notes),
        files=files,
    )
    deliverables(report, out, files, notes)
    report = replace(report, notes=tuple(notes), files=files)
    write_text(files["summary"], report.summary() + "\n", inputs=inputs)
    return report


def _rerun(
    out: Path,
    task: Task,
    named: Topology | None,
    design_requirements: DesignRequirements | None,
    settings: dict[str, Any],
    time_limit: float,
    resume: bool,
    overwrite: bool,
) -> Design | None:
    """The design of an earlier run of this task and options in ``out`` that this run
    continues (:func:`handsynth.pipeline._rerun.earlier_run`, with the requirements as the
    file records them); ``None`` with ``resume`` or ``overwrite``, which say what to do."""
    if resume and overwrite:
        raise InputError("resume and overwrite exclude each other: continue a design or replace it")
    if resume or overwrite:
        return None
    merged = (task.design or DesignRequirements()).merged(design_requirements)
    requirements_record = json.loads(json.dumps(merged.resolved(task).to_dict()))
    settings = {**settings, "time_limit": float(time_limit)}
    return earlier_run(out, task, named, requirements_record, settings)


def _atlas(
    task: Task,
    named: Topology | None,
    edges: int | str | Sequence[int],
    mode: str,
    requirement: MobilityRequirement | None,
    progress: bool,
) -> AtlasResult:
    """Type synthesis for the task's ``m`` and fingertips (a task with contacts on links:
    the atlas of trees with them on marked inner vertices)."""
    kinds = task.kinds if task.partial else None
    inner = 0
    # contacts that name one link (a link group) are one target of the atlas
    grouped = representatives(task) if any(task.links) and named is None else task
    if any(task.links):
        inner = len(named.inner_contacts) if named is not None else inner_contact_count(grouped)
    with atlas_bar(enabled=progress) as on_atlas_progress:
        return type_synthesis(
            task.n_conditions,
            grouped.n_fingertips if named is None else len(set(named.fingertips)),
            edges,
            mode=mode,
            requirement=requirement,
            on_progress=on_atlas_progress,
            fingertip_kinds=None if inner else kinds,
            inner_contacts=inner,
        )


def _candidates(
    task: Task,
    named: Topology | None,
    atlas: AtlasResult,
    requirement: MobilityRequirement | None,
    rank_by: str | Sequence[str],
    max_topologies: int,
) -> tuple[list[Topology], str, bool]:
    """The topologies to try in order, why the first, and whether it is in the atlas."""
    if named is None:
        candidates, reason = choose(atlas, requirement, rank_by)
        if task.partial and not any(task.links):  # a labelled atlas: a tree once per labelling
            candidates = first_per_tree(candidates, lambda t: t)
        if any(task.links):  # one link group on each link: only a group's contacts share one
            candidates = [t for t in candidates if not shares_links(t)]
            candidates, unplaced = placeable(task, candidates, max_topologies)
            if unplaced:
                reason += (
                    f"; the {len(unplaced)} ranked before it have no place for the task's "
                    "contacts on links"
                )
        candidates = candidates[:max_topologies]
    else:
        candidates = [named]
        reason = "named by the user"
    key = canonical_form(candidates[0])
    in_atlas = any(canonical_form(e.topology) == key for e in atlas.solvable_entries)
    if named is not None:
        reason += (
            " (one of the atlas's solvable topologies)"
            if in_atlas
            else " (not one of the atlas's solvable topologies)"
        )
    return candidates, reason, in_atlas


def _resumed_first(
    plans: list[Plan], design: Path, task: Task, rerun: Design | None
) -> list[Plan]:
    """The plans with the topology and assignment of the design file to continue first."""
    for n, (t, _, pin_notes) in enumerate(plans):
        earlier = resumed_assignment(design, t, task.names)
        if earlier is not None:  # continue that topology and assignment first
            return [(t, (earlier,), pin_notes), *plans[:n], *plans[n + 1 :]]
    tried = ", ".join(format_topology(p[0]) for p in plans)
    if rerun is not None:
        raise InputError(
            f"{design}: holds {solutions_text(len(rerun.solutions))} of an "
            f"earlier run (a design of {rerun.notation}, this run designs {tried}); "
            "continue it with --resume or replace it with --overwrite"
        )
    raise InputError(
        f"{design}: cannot resume: it is not a design of this task's fingertips with {tried}"
    )


@dataclass
class _Runner:
    """The synthesis of the planned assignments, topology by topology, until one solves
    (or every assignment, with ``all_assignments``)."""

    task: Task
    out: Path
    files: dict[str, Path]
    inputs: list[tuple[str, Any]]
    requirement: MobilityRequirement | None
    all_assignments: bool
    rerun: Design | None
    options: dict[str, Any]

    def run(
        self, plans: Sequence[Plan]
    ) -> tuple[list[AssignmentRun], list[CheckResult], list[str]]:
        """The runs, the check of every topology tried and the notes, in order."""
        task, files = self.task, self.files
        resume = self.options["resume"]
        notes: list[str] = []
        runs: list[AssignmentRun] = []
        checks: list[CheckResult] = []
        for n_topology, (chosen, assignments, pin_notes) in enumerate(plans):
            kinds = None if not task.partial else leaf_kinds(task, chosen, assignments[0])
            check = _check(chosen, task.n_conditions, self.requirement, kinds)
            checks.append(check)
            write_json(files["check"], check.to_dict(), self.inputs)
            notes += pin_notes
            if len(assignments) > 1:
                notes.append(
                    f"{len(assignments)} distinct fingertip assignments for "
                    f"{format_topology(chosen)} (up to its symmetries); "
                    + ("all solved" if self.all_assignments else "tried in order until one solves")
                )
            if resume and not runs and files["design"].exists() and self.rerun is None:
                notes.append(f"resumed the assignment of {files['design']}: {assignments[0]}")
            for assignment in assignments:
                runs.append(self._one(chosen, assignment, len(runs) + 1))
                if runs[-1].solved and not self.all_assignments:
                    break
            if any(r.solved for r in runs):
                break
            if n_topology + 1 < len(plans):
                notes.append(
                    f"{format_topology(chosen)}: no solution for any fingertip assignment "
                    f"(time limit {self.options['time_limit']:g} s each): trying the next "
                    f"ranked topology, {format_topology(plans[n_topology + 1][0])}"
                )
        if self.rerun is not None:
            held = len(self.rerun.solutions)
            notes.insert(0, rerun_note(files["design"], held, runs[0].synthesis))
        return runs, checks, notes

    def _one(self, topology: Topology, assignment: Any, k: int) -> AssignmentRun:
        """The synthesis of assignment number ``k`` (design.json for the first)."""
        options = dict(self.options)
        path = self.files["design"] if k == 1 else self.out / f"design-{k}.json"
        if self.rerun is not None and k == 1:
            # a rerun solves again only what fails its re-verification: a first run that
            # stopped short of n_solutions is continued with --resume
            options["n_solutions"] = min(options["n_solutions"], len(self.rerun.solutions))
        options["resume"] = options["resume"] and k == 1
        assigned = replace(
            self.task, edges=assignment.edges, links=(None,) * self.task.n_fingertips
        )
        synthesis = _synthesize(
            topology,
            assigned,
            output=path,
            equations=self.files["equations"] if k == 1 else self.out / f"equations-{k}.txt",
            **options,
        )
        return AssignmentRun(topology, assignment, synthesis, path)


def _keep_files(
    runs: list[AssignmentRun],
    chosen_run: int,
    out: Path,
    files: dict[str, Path],
    inputs: list[tuple[str, Any]],
) -> None:
    """``design.json`` and ``equations.txt`` hold the kept run's; run 1 keeps copies."""
    if chosen_run != 0:
        first = out / "design-1.json"
        copy_text(runs[0].design, first, inputs)
        copy_text(files["equations"], out / "equations-1.txt", inputs)
        runs[0] = replace(runs[0], design=first)
        copy_text(runs[chosen_run].design, files["design"], inputs)
        copy_text(out / f"equations-{chosen_run + 1}.txt", files["equations"], inputs)
    if len(runs) > 1:
        for k, run in enumerate(runs, start=1):
            files[f"design {k}"] = run.design


def _synthesize(
    topology: Topology, task: Task, *, progress: bool, n_solutions: int, **options: Any
) -> SynthesisReport:
    """:func:`handsynth.synthesis.synthesize` with a progress bar when ``progress``."""
    with solver_bar(n_solutions, enabled=progress) as on_progress:
        return synthesize(
            topology, task, n_solutions=n_solutions, on_progress=on_progress, **options
        )


def _check(
    topology: Topology,
    m: int,
    requirement: MobilityRequirement | None,
    kinds: Sequence[str] | None = None,
) -> CheckResult:
    """Solvability (for the fingertips' kinds, where some fixes less than a frame), and
    mobility against the requirement (or for point contacts)."""
    if requirement is None:
        return check_topology(topology, positions=m, contact=INFO_CONTACT, fingertip_kinds=kinds)
    return check_topology(topology, positions=m, requirement=requirement, fingertip_kinds=kinds)
