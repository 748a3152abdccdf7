"""`evomorph simulate`: JSON lines out, exit status 2 with a clear message for bad input."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from named_bodies import OVERLAP_ACROSS_LINKS

from evomorph.body.grid import place
from evomorph.body.tree import parse_body
from evomorph.brain.weights import CpgWeights
from evomorph.cli import main
from evomorph.sim.terrain import rough_terrain, save_terrain

BODY = {
    "type": "core",
    "children": {
        "front": {"type": "hinge", "children": {"front": {"type": "brick"}}},
        "left": {"type": "linear_actuator"},
    },
}


@pytest.fixture
def files(tmp_path: Path) -> dict[str, str]:
    body_path = tmp_path / "body.json"
    body_path.write_text(json.dumps(BODY))
    brain = CpgWeights.random(place(parse_body(BODY)), np.random.default_rng(1))
    robot_path = tmp_path / "robot.json"
    robot_path.write_text(json.dumps({"body": BODY, "brain": brain.to_dict()}))
    bad_json = tmp_path / "bad.json"
    bad_json.write_text("{not json")
    wrong = tmp_path / "wrong.json"
    wrong.write_text(json.dumps({"body": BODY, "brain": {"own": [1.0]}}))
    return {
        "body": str(body_path),
        "robot": str(robot_path),
        "bad": str(bad_json),
        "wrong": str(wrong),
        "dir": str(tmp_path),
    }


def _run(argv, capsys) -> tuple[int, list[dict], str]:
    code = main(["simulate", *argv])
    out, err = capsys.readouterr()
    return code, [json.loads(line) for line in out.splitlines() if line.strip()], err


def test_simulate_prints_one_line_per_robot_and_a_summary(files, capsys) -> None:
    code, lines, _ = _run(
        [files["robot"], files["body"], "--random-brain", "3", "--seconds", "2", "--threads", "2"],
        capsys,
    )
    assert code == 0 and len(lines) == 3
    for line in lines[:2]:
        assert {"fitness", "start", "end", "path_length", "valid", "reason"} <= set(line)
        assert line["valid"] is True and line["start"] == pytest.approx([0.0, 0.0], abs=1e-12)
        # the physics diagnostics (docs/method.md §4.6): nothing the validity rule flags
        assert line["flagged"] == "" and line["diagnostics"]["warnings"] == {}
        diagnostics = line["diagnostics"]
        assert diagnostics["start_penetration_m"] == 0.0
        assert 0.0 < diagnostics["terrain_penetration_m"] < 0.02
        assert diagnostics["peak_core_speed_m_s"] > 0.0
    assert lines[2]["evaluations"] == 2 and lines[2]["evaluations_per_s"] > 0
    assert set(lines[2]) == {"evaluations", "wall_s", "evaluations_per_s"}


def test_random_brain_is_seeded(files, capsys) -> None:
    args = [files["body"], "--random-brain", "7", "--seconds", "1"]
    _, a, _ = _run(args, capsys)
    _, b, _ = _run(args, capsys)
    assert a[0] == b[0]


def test_rough_terrain_file(files, capsys) -> None:
    path = Path(files["dir"]) / "hills.npz"
    save_terrain(rough_terrain(size_m=3.0, seed=2), path)
    code, lines, _ = _run([files["robot"], "--terrain", str(path), "--seconds", "1"], capsys)
    assert code == 0 and lines[0]["valid"]


def test_overlapping_body_is_reported_invalid(files, capsys) -> None:
    path = Path(files["dir"]) / "overlap.json"
    path.write_text(json.dumps(OVERLAP_ACROSS_LINKS))  # two links no joint joins overlap
    code, lines, _ = _run([str(path), "--random-brain", "0", "--seconds", "1"], capsys)
    assert code == 0
    assert lines[0]["valid"] is False and "overlap" in lines[0]["reason"]
    assert lines[0]["fitness"] is None  # −inf is not JSON
    assert lines[0]["diagnostics"] is None and lines[0]["flagged"] == ""  # it never ran


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["missing.json"], "cannot read"),
        (["@bad"], "malformed JSON"),
        (["@wrong"], "own weights"),
        (["@body"], "--random-brain"),
        (["@robot", "--seconds", "-1"], "seconds"),
        (["@robot", "--timestep", "0"], "timestep"),
        (["@robot", "--terrain", "hills"], "unknown terrain"),
        (["@robot", "--threads", "0"], "threads"),
    ],
)
def test_bad_input_exits_with_status_2(files, capsys, extra, message) -> None:
    argv = [files[a[1:]] if a.startswith("@") else a for a in extra]
    code = main(["simulate", *argv])
    _, err = capsys.readouterr()
    assert code == 2
    assert message in err and err.startswith("evomorph simulate: error:")


def test_console_script_exit_status(files) -> None:
    proc = subprocess.run(
        [sys.executable, "-m", "evomorph.cli", "simulate", files["bad"]],
        capture_output=True,
        text=True,
        check=False,
    )
    assert proc.returncode == 2 and "malformed JSON" in proc.stderr


def test_config_and_condition_simulate_as_the_condition_does(files, capsys, tmp_path) -> None:
    """A run's robot replays under its condition's physics: the LA force override of the
    condition reaches `simulate` (as --la-force does), and it changes the outcome."""
    config = tmp_path / "study.yaml"
    config.write_text(
        json.dumps(
            {
                "seeds": [1],
                "terrains": {"plain": {"kind": "plain"}},
                "conditions": {
                    "strong": {
                        "terrain": "plain",
                        "modules": ["brick", "hinge", "linear_actuator"],
                        "linear_actuator": {"force_n": 2.0},
                    }
                },
                "experiments": {},
                "simulation": {"seconds": 3.0},
            }
        )
    )
    _, by_condition, _ = _run(
        [files["robot"], "--config", str(config), "--condition", "strong"], capsys
    )
    _, by_flag, _ = _run([files["robot"], "--la-force", "2.0", "--seconds", "3"], capsys)
    _, default, _ = _run([files["robot"], "--seconds", "3"], capsys)
    assert by_condition[0]["end"] == by_flag[0]["end"]  # same physics, bit for bit
    assert by_condition[0]["end"] != default[0]["end"]  # the reference LA moves differently
    code = main(["simulate", files["robot"], "--config", str(config)])
    assert code == 2
    assert "--config and --condition go together" in capsys.readouterr().err


def test_mujoco_warnings_go_to_the_reason_and_stderr_not_to_a_log_file(tmp_path) -> None:
    """MuJoCo's default handler appends its warnings to ./MUJOCO_LOG.TXT: a robot that blows up
    (a legal config: evomorph's earlier position servo, 100 N linear actuators and a 0.05 s
    step; the reference's velocity servo stays stable there) leaves no such file in the folder
    the command runs in; the warning is in its reason and on stderr."""
    legs = {"type": "linear_actuator", "children": {"front": {"type": "brick"}}}
    body = {
        "type": "core",
        "children": {
            "front": {"type": "linear_actuator", "children": {"front": legs}},
            "left": {"type": "linear_actuator"},
            "right": {"type": "linear_actuator"},
        },
    }
    (tmp_path / "robot.json").write_text(json.dumps(body))
    study = {
        "seeds": [1],
        "reference": {"physics": [], "bugs": []},
        "terrains": {"flat": {"kind": "plain"}},
        "conditions": {
            "la": {
                "terrain": "flat",
                "modules": ["brick", "hinge", "linear_actuator"],
                "linear_actuator": {"force_n": 100.0},
            },
            "nola": {"terrain": "flat"},
        },
        "experiments": {"e": {"conditions": ["la", "nola"]}},
    }
    config = tmp_path.parent / f"{tmp_path.name}_study.json"
    config.write_text(json.dumps(study))
    command = [sys.executable, "-m", "evomorph.cli", "simulate", "robot.json", "--random-brain"]
    command += ["1", "--seconds", "5", "--timestep", "0.05", "--config", str(config)]
    command += ["--condition", "la"]
    proc = subprocess.run(command, cwd=tmp_path, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    result = json.loads(proc.stdout.splitlines()[0])
    assert result["valid"] is False
    assert "MuJoCo warning BADQACC: Nan, Inf or huge value in QACC" in result["reason"]
    assert "MuJoCo warning: Nan, Inf or huge value in QACC" in proc.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["robot.json"]
