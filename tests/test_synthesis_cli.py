"""``handsynth task`` and ``handsynth synthesize`` on the command line."""

from __future__ import annotations

import json

import numpy as np
import pytest

from handsynth.cli import main
from handsynth.synthesis._task import load_task, random_task
from handsynth.topology import Topology


def _run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    try:
        code = main(list(argv))
    except SystemExit as exc:  # argparse usage errors
        code = int(exc.code or 0)
    out, err = capsys.readouterr()
    return code, out, err


def test_task_random_writes_a_task_of_a_random_hand(tmp_path, capsys):
    path = tmp_path / "task.toml"
    code, out, _ = _run(
        capsys, "task", "random", "--topology", "2-(1-(2,2),2)", "--poses", "5",
        "--velocities", "2,3", "--accelerations", "2", "--seed", "3", "-o", str(path),
    )  # fmt: skip
    assert code == 0
    assert "m = 8" in out
    task = load_task(path)
    expected, _ = random_task(
        Topology([0, 1, 1, 2, 2], [2, 1, 2, 2, 2]), 5, velocities=(2, 3), accelerations=(2,), seed=3
    )
    assert task.isclose(expected, tol=1e-12)
    header = path.read_text().splitlines()[0]
    assert header == "# A random task for the topology 2-(1-(2,2),2):"


def test_task_random_json(tmp_path, capsys):
    path = tmp_path / "task.json"
    code, _, _ = _run(capsys, "task", "random", "--topology", "1-(2,2)", "--poses", "3",
                      "-o", str(path))  # fmt: skip
    assert code == 0
    assert len(json.loads(path.read_text())["fingertip"]) == 2


def test_task_check_summarises_and_matches_a_topology(tmp_path, capsys):
    path = tmp_path / "task.toml"
    assert main(["task", "random", "--topology", "2-(2,2)", "--poses", "5", "-o", str(path)]) == 0
    capsys.readouterr()
    code, out, _ = _run(capsys, "task", "check", str(path))
    assert code == 0
    assert "2 fingertips (fingertip_1, fingertip_2), 5 poses" in out
    code, out, _ = _run(capsys, "task", "check", str(path), "--topology", "2-(2,2)")
    assert code == 0
    assert "'fingertip_1' -> edge 2, 'fingertip_2' -> edge 3" in out
    assert "solvable: m = 5 matches the tree's m = 5" in out
    code, out, _ = _run(capsys, "task", "check", str(path), "--topology", "1-(2,2)")
    assert code == 1
    assert "overconstrained for m = 5: R-(2R,2R) (m = 27/7)" in out


@pytest.mark.parametrize(
    ("argv", "expected"),
    [
        (["task", "check", "{dir}/missing.toml"], "missing.toml"),
        (
            ["task", "check", "{dir}/bad.toml"],
            "bad.toml: fingertip 'fingertip_1', pose 1: quaternion has zero length",
        ),
        (["task", "check", "{dir}/bad.toml", "--topology", "2-(2,2)"], "quaternion has zero"),
        (
            ["task", "random", "--topology", "2-(2,", "--poses", "3", "-o", "{dir}/t.toml"],
            "topology '2-(2,'",
        ),
        (
            [
                "task",
                "random",
                "--topology",
                "2-(2,2)",
                "--poses",
                "3",
                "--velocities",
                "x",
                "-o",
                "{dir}/t.toml",
            ],
            "--velocities must be whole numbers",
        ),
        (
            [
                "task",
                "random",
                "--topology",
                "2-(2,2)",
                "--poses",
                "3",
                "--velocities",
                "5",
                "-o",
                "{dir}/t.toml",
            ],
            "velocity state at pose 5",
        ),
        (["task", "random", "--topology", "2-(2,2)", "-o", "{dir}/t.toml"], "--poses"),
    ],
)
def test_task_errors_exit_2_with_one_line(tmp_path, capsys, argv, expected):
    (tmp_path / "bad.toml").write_text(
        "[[fingertip]]\nposes = [ { position = [0, 0, 0], quaternion = [0, 0, 0, 0] } ]\n"
    )
    code, out, err = _run(capsys, *[a.format(dir=tmp_path) for a in argv])
    assert code == 2
    assert out == ""
    assert len(err.strip().splitlines()) == 1, err
    assert expected in err
    assert "Traceback" not in err


def test_task_random_header_has_no_floating_noise(tmp_path, capsys):
    path = tmp_path / "task.toml"
    main(["task", "random", "--topology", "2-(2,2)", "--poses", "2", "--scale", "0.1",
          "-o", str(path)])  # fmt: skip
    task = load_task(path)
    assert np.abs(task.positions).max() < 0.5  # fingertips near a hand of size 0.1
    assert "--scale 0.1" in path.read_text()
