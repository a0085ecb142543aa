"""The README's hardware steps, run as written (emulated arm, driver, `rmini run --hardware`).

The lines are read from the README's `hardware-steps` block; the only changes are the pty
path the emulator prints (the README's /dev/pts/N) and a test-unique `--lcm-url` on the
driver and the run, so parallel test runs on one machine cannot hear each other.
"""

import json
import re
import shlex

from harness import PYTHON, ManagedProcess
from helpers import REPO


def _readme_steps() -> list[list[str]]:
    text = (REPO / "README.md").read_text()
    block = re.search(r"<!-- hardware-steps.*?-->\n```sh\n(.*?)```", text, re.S).group(1)
    steps = []
    for line in block.strip().splitlines():
        words = shlex.split(line.split("#")[0].replace(" &", ""))
        assert words[0] == ".venv/bin/rmini", line
        steps.append(words[1:])
    return steps


def test_the_readme_has_three_hardware_steps():
    assert [step[0] for step in _readme_steps()] == ["emulate-arm", "driver", "run"]


def test_the_readme_hardware_steps_run_a_benchmark_cycle_from_inside_the_margin(procs, lcm_url, tmp_path):
    emulate, drive, run = _readme_steps()
    arm = procs.emulator(*emulate[2:])  # EmulatorProcess adds `emulate-arm --pty` itself
    assert emulate[:2] == ["emulate-arm", "--pty"]
    drive = [arm.path if word == "/dev/pts/N" else word for word in drive]
    # Real-time by its own request (harness.realtime says why not from spawn).
    driver = procs.add(ManagedProcess([PYTHON, "-m", "rmini_drake.cli", *drive, "--lcm-url", lcm_url], "driver"))
    out = tmp_path / "run"
    diagram = procs.add(ManagedProcess([PYTHON, "-m", "rmini_drake.cli", *run, "--lcm-url", lcm_url,
                                        "--output", str(out), "--no-progress"], "diagram"))
    # A str message, so pytest prints it whole (a tuple is cut to 240 characters, which hid
    # the fault the driver named in CI).
    assert diagram.wait(timeout=120) == 0, "\n".join(
        ["diagram:", *diagram.stderr[-5:], "driver:", *driver.stderr[-8:], "arm:",
         *[json.dumps(e) for e in arm.events() if e.get("event") == "loop_stall"][-5:], *arm.output[-1:]])
    assert any("inside the 0.025 m clearance margin: moving out of it first" in line for line in diagram.stderr)
    summary = json.loads((out / "summary.json").read_text())
    assert not summary["collided"] and summary["station_fault"] is None
    assert summary["legs_completed"] >= 1
