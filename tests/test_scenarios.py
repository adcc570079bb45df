"""Every built-in scenario loads, builds and simulates briefly with finite, in-limit commands."""

import numpy as np
import pytest

from opspace.diagrams.run import run_scenario
from opspace.diagrams.scenario import builtin_scenarios, load_scenario, save_scenario


@pytest.mark.parametrize("name", sorted(builtin_scenarios()))
def test_builtin_scenario_simulates(name):
    scenario = load_scenario(name, ["duration=0.2"])
    result = run_scenario(scenario)
    assert np.all(np.isfinite(result.log["tau"])) and np.all(np.isfinite(result.log["q"]))
    assert result.metrics["torque_ratio_max"] <= 1.0
    assert result.metrics["non_finite_held_samples"] == 0


@pytest.mark.parametrize("name", sorted(builtin_scenarios()))
def test_resolved_scenario_round_trips(tmp_path, name):
    scenario = load_scenario(name)
    save_scenario(scenario, tmp_path / "scenario.yaml")
    again = load_scenario(str(tmp_path / "scenario.yaml"))
    save_scenario(again, tmp_path / "again.yaml")
    assert (tmp_path / "scenario.yaml").read_text() == (tmp_path / "again.yaml").read_text()
