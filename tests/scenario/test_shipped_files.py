"""Every YAML file shipped in scenarios/ loads as what it is: a scenario, an experiment or a sweep."""

from pathlib import Path

import pytest
import yaml
from helpers import REPO

from rmini_drake.scenario.loader import load_scenario
from rmini_drake.simulation.experiment import load_experiment
from rmini_drake.sweep.spec import load_sweep

SHIPPED = sorted((REPO / "scenarios").glob("*.yaml"))


def test_there_are_shipped_files():
    assert len(SHIPPED) >= 10


@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: p.name)
def test_a_shipped_file_loads(path: Path):
    raw = yaml.safe_load(path.read_text())
    if "rows" in raw:
        spec, scenarios = load_experiment(path)
        assert len(scenarios) == len(spec.rows) > 0
    elif "grid" in raw or "seeds" in raw:
        assert load_sweep(path).name == raw["name"]
    else:
        assert load_scenario(path).spec.name == raw["name"]
