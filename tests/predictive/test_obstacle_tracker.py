"""`rmini obstacle-tracker`'s parts (the scripted samples, the diagram clock) and its bad input.
The process itself runs against the diagram in tests/hardware/test_predictive_on_hardware.py."""

import numpy as np
import pytest
from helpers import REPO, assert_one_line_error, run_rmini

from rmini_drake.commands.obstacle_tracker import DiagramClock, scripted_positions
from rmini_drake.scenario.loader import load_scenario

SCENARIO = REPO / "scenarios" / "hardware_predictive.yaml"


def test_scripted_positions_follow_the_scenario_with_seeded_noise_and_dropout():
    scenario = load_scenario(SCENARIO, overrides={"perception.noise_std_m": 0.01, "perception.dropout": 0.3})
    obstacles, perception = list(scenario.moving_obstacles), scenario.spec.perception
    assert scripted_positions(obstacles, 1.0, perception, seed=0, index=30) == {}  # before it appears (8 s)
    samples = [scripted_positions(obstacles, 9.0 + k / 30, perception, seed=0, index=270 + k) for k in range(300)]
    kept = [s for s in samples if s]
    assert 0.6 < len(kept) / len(samples) < 0.8  # about 30 % dropped
    k = next(i for i, s in enumerate(samples) if s)
    error = samples[k]["cylinder"] - obstacles[0].motion.sample(9.0 + k / 30).position
    assert 0 < np.linalg.norm(error) < 0.06  # noisy, within 3.5 sigma per axis
    again = scripted_positions(obstacles, 9.0 + k / 30, perception, seed=0, index=270 + k)
    assert np.array_equal(again["cylinder"], samples[k]["cylinder"])  # seeded: the same draw


def test_the_diagram_clock_follows_new_command_utimes_only():
    clock = DiagramClock()
    assert clock.now(10.0) is None  # nothing heard: no clock, nothing published
    clock.heard(2_000_000, now=10.0)
    assert clock.now(10.5) == pytest.approx(2.5)
    clock.heard(2_000_000, now=11.0)  # a republished command (faulted station): not a new time
    assert clock.now(11.0) == pytest.approx(3.0)
    clock.heard(3_010_000, now=11.0)
    assert clock.now(11.0) == pytest.approx(3.01)


@pytest.mark.parametrize("setting, fragments", [
    ("perception.source=radar", ["perception.source", "unknown source 'radar'"]),
    ("perception.channel=''", ["perception.channel", "non-empty"]),
    ("perception.timeout_s=0", ["perception.timeout_s", "must be a positive time"]),
])
def test_bad_perception_input_is_one_line_naming_the_key(setting, fragments):
    assert_one_line_error(run_rmini("obstacle-tracker", SCENARIO, "--set", setting, "--duration", "1"), *fragments)


def test_a_url_the_tracker_cannot_use_is_one_line():
    assert_one_line_error(run_rmini("obstacle-tracker", SCENARIO, "--lcm-url", "memq://", "--duration", "1"),
                          "memq://", "only inside one process")
