"""Imports go one way: scene <- scenario <- systems / station / simulation (checked in fresh interpreters)."""

import json
import subprocess
import sys

import pytest

LAYERS_ABOVE_SCENARIO = ("rmini_drake.simulation", "rmini_drake.systems", "rmini_drake.station", "rmini_drake.hardware")


def _imported_by(module: str) -> list[str]:
    code = f"import json, sys; import {module}; print(json.dumps(sorted(sys.modules)))"
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    return [name for name in json.loads(result.stdout.strip().splitlines()[-1]) if name.startswith("rmini_drake")]


@pytest.mark.parametrize("layer", LAYERS_ABOVE_SCENARIO)
def test_the_scenario_loader_imports_nothing_from_the_layers_above(layer):
    loaded = _imported_by("rmini_drake.scenario.loader")
    assert [name for name in loaded if name == layer or name.startswith(layer + ".")] == []


@pytest.mark.parametrize("layer", ("rmini_drake.scenario", "rmini_drake.planning", *LAYERS_ABOVE_SCENARIO))
def test_the_scene_imports_nothing_from_the_layers_above(layer):
    loaded = _imported_by("rmini_drake.scene")
    assert [name for name in loaded if name == layer or name.startswith(layer + ".")] == []


def test_the_systems_do_not_import_the_simulation_runner():
    loaded = _imported_by("rmini_drake.systems.cycle_space_planner")
    assert [name for name in loaded if name.startswith("rmini_drake.simulation")] == []
