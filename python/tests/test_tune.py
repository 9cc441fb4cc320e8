"""quadlab.tune: a tiny tuning run twice gives the same result, equal to the
CLI's, and the tuned controller flies through quadlab.simulate."""

from __future__ import annotations

import json
import tomllib

import pytest

import quadlab
from conftest import run_cli

SPEC = """
seed = 3
samples = 2
generations = 2
population = 4

[[scenarios]]
scenario = "gust"
duration = 1.0

[uncertainty]
mass = { dist = "uniform", percent = 10 }

[controller]
kind = "lqi"
motor_time_constant = 0.03

[parameters.q_z]
paths = ["q_diag[2]"]
min = 0.1
max = 100.0
scale = "log"

[constraints]
settle_band = 0.5
"""


def test_tune_is_deterministic_matches_the_cli_and_its_controller_flies(cli, tmp_path):
    spec = tmp_path / "spec.toml"
    spec.write_text(SPEC)
    first = quadlab.tune(spec, tmp_path / "one", threads=1)
    second = quadlab.tune(tomllib.loads(SPEC), tmp_path / "two", threads=2)
    assert first == second
    assert len(first["generations"]) == 2
    for g in first["generations"]:
        assert g["best"] <= g["median"]
    assert set(first["final_parameters"]) == {"q_z"}
    assert 0.1 <= first["final_parameters"]["q_z"] <= 100.0
    controller = first["controller"]
    assert controller["kind"] == "lqi"
    assert controller["q_diag"][2] == pytest.approx(first["final_parameters"]["q_z"], rel=1e-12)

    # the CLI writes the same tuning and the same controller table
    run_cli(cli, "tune", str(spec), "--out", str(tmp_path / "cli"), "--threads", "2")
    record = json.loads((tmp_path / "cli" / "tuning.json").read_text())
    assert record == {k: v for k, v in first.items() if k != "controller"}
    table = tomllib.loads((tmp_path / "cli" / "controller.toml").read_text())["controller"]
    assert table == controller

    # the returned table flies in a scenario dict, as its tuning flew it
    flight = quadlab.simulate(
        {
            "name": "gust-tuned",
            "plant": "nonlinear",
            "dt": 0.0005,
            "control_period": 0.002,
            "duration": 1.0,
            "params": {"drag": [0.3, 0.3, 0.3]},
            "initial": {"z": 1.0},
            "actuator": {"limits": True, "motor_time_constant": 0.03},
            "controller": controller,
        }
    )
    assert flight["status"] == "completed"
    assert flight["metrics"]["sampled_data"]["stable"] is True
    assert abs(flight["z"][-1] - 1.0) < 0.05


def test_tune_errors_name_the_field(tmp_path):
    with pytest.raises(ValueError, match="generations"):
        quadlab.tune(tomllib.loads(SPEC) | {"generations": 0}, tmp_path / "bad")
    with pytest.raises(ValueError, match="threads"):
        quadlab.tune(tomllib.loads(SPEC), tmp_path / "bad2", threads=0)
