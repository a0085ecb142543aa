"""Bad scenario input for `rmini run`: one line naming file, key and problem; exit code 2."""

import pytest
from helpers import REPO, assert_one_line_error, run_rmini

DYNAMIC = (REPO / "scenarios" / "seed_dynamic_50.yaml").read_text()


@pytest.mark.parametrize("edit, fragments", [
    (lambda t: t.replace("amplitude_m: 0.7", "amplitude: 0.7"),
     ["moving_obstacles[0].harmonic.amplitude", "unknown key"]),
    (lambda t: t.replace("frequency_hz: 0.6", "frequency_hz: .inf"), ["harmonic.frequency_hz", "must be finite"]),
    (lambda t: t.replace("size: [0.1, 1.0]", "size: [-0.1, 1.0]"), ["moving_obstacles[0]", "sizes must be positive"]),
    (lambda t: t.replace("duration_s: 300.0", "duration_s: -5"), ["duration_s", "must be positive"]),
    (lambda t: t.replace("speed_scaling: 0.5", "speed_scaling: 1.5"), ["speed_scaling", "must be in (0, 1]"]),
    (lambda t: t.replace("speed_scaling: 0.5", "speed_scaling: fast"), ["speed_scaling", "expected a number"]),
    (lambda t: t.replace("mode: paper", "mode: psychic"), ["planning.mode", "unknown mode 'psychic'"]),
    (lambda t: t.replace("appear_time_s: 5.0", "appear_time_s: -1.0"), ["appear_time_s", "must not be negative"]),
    (lambda t: t.replace("    harmonic:", "    waypoints: {points: [[1, 0, 0.5]], times_s: [0]}\n    harmonic:"),
     ["moving_obstacles[0]", "exactly one motion"]),
    (lambda t: t.replace("center: [1.0, 0.0, 0.5]", "center: [0.4, 0.25, 0.5]").replace("amplitude_m: 0.7",
                                                                                          "amplitude_m: 0.0"),
     ["moving_obstacles[0]", "appears inside the arm"]),
    (lambda t: t.replace("  pose: [0.0, 0.71, 0.0, 0.71, 0.46, -0.29, 0.43]", "  pose: [0, 0, 0, 1, 2.0, 0, 0.4]"),
     ["goal.pose", "unreachable"]),
    (lambda t: t + "robot_model: models/nope.urdf\n", ["robot_model", "model file not found"]),
])
def test_bad_dynamic_scenario_is_a_one_line_error(tmp_path, edit, fragments):
    path = tmp_path / "bad.yaml"
    path.write_text(edit(DYNAMIC))
    # --duration is an overlay: it would replace the file's own bad duration_s before validation.
    duration = [] if fragments[0] == "duration_s" else ["--duration", "1"]
    result = run_rmini("run", path, *duration, "--output", tmp_path / "out", "--no-progress")
    assert_one_line_error(result, "bad.yaml", *fragments)
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("args, fragment", [
    (["--duration", "0"], "--duration must be a positive"),
    (["--speed", "0"], "--speed must be in (0, 1]"),
])
def test_bad_run_arguments(tmp_path, args, fragment):
    result = run_rmini("run", REPO / "scenarios" / "seed_dynamic_50.yaml", *args, "--output", tmp_path / "o")
    assert_one_line_error(result, fragment)
