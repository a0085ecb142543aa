"""Rendering the simulation diagram (Graphviz) into diagrams/, and checking it is current.

The DOT text comes from Drake's GetGraphvizString; its system ids depend on how many
systems the process built before, so they are renumbered in order of appearance. The
SVG is rendered by Graphviz's `dot` and carries the SHA-256 of the DOT it was made from,
so a test can tell a stale picture without Graphviz installed. Run from the repository
root (the folders are relative paths).
"""

from __future__ import annotations

import hashlib
import re
import shutil
import subprocess
from pathlib import Path

from rmini_drake.errors import RminiUserError

# A maintainer's command, run from the repository root (like `git`): relative paths.
DIAGRAMS_DIR = Path("diagrams")
SCENARIOS_DIR = Path("scenarios")

DIAGRAM_SCENARIO = SCENARIOS_DIR / "seed_dynamic_50.yaml"
DOT_PATH = DIAGRAMS_DIR / "simulation.dot"
SVG_PATH = DIAGRAMS_DIR / "simulation.svg"
_ID = re.compile(r"\b(clusters|cluster|s|_)(\d+)")
_DRAKE_LINE = re.compile(r"^// drake (\S+)$", re.MULTILINE)


def normalise_ids(dot: str) -> str:
    """Renumbers system ids in order of appearance and sorts each run of edge lines
    (Drake emits edges in pointer order, which differs between processes)."""
    mapping: dict[str, str] = {}

    def renumber(match):
        number = match.group(2)
        mapping.setdefault(number, str(len(mapping) + 1))
        return match.group(1) + mapping[number]
    lines, out, run = _ID.sub(renumber, dot).splitlines(), [], []
    for line in lines + [""]:
        if " -> " in line:
            run.append(line)
            continue
        out += sorted(run) + [line]
        run = []
    return "\n".join(out[:-1]) + "\n"


def simulation_dot() -> str:
    """The DOT text of the simulation diagram built from the reference scenario."""
    from pydrake.geometry import Meshcat

    from rmini_drake.scenario.loader import build_planning_problem, load_scenario
    from rmini_drake.simulation.diagram_builder import build_simulation
    from rmini_drake.station import make_station

    scenario = load_scenario(DIAGRAM_SCENARIO)
    problem = build_planning_problem(scenario, parallelism=False)
    station = make_station(scenario, hardware=False, meshcat=Meshcat(), initial_position=problem.initial_q)
    sim = build_simulation(scenario, problem, station=station)
    # Drake's own systems gain ports between versions, so the picture names the version.
    return f"// drake {drake_version()}\n" + normalise_ids(sim.diagram.GetGraphvizString(max_depth=2))


def drake_version() -> str:
    from importlib.metadata import version
    return version("drake")


def committed_drake_version() -> str | None:
    if not DOT_PATH.exists():
        return None
    match = _DRAKE_LINE.search(DOT_PATH.read_text())
    return match.group(1) if match else None


def dot_hash(dot: str) -> str:
    return hashlib.sha256(dot.encode()).hexdigest()


def svg_source_hash(svg_text: str) -> str | None:
    match = re.search(r"<!-- rmini source-sha256: ([0-9a-f]{64}) -->", svg_text)
    return match.group(1) if match else None


def render(dot: str) -> tuple[Path, Path]:
    if shutil.which("dot") is None:
        raise RminiUserError("Graphviz `dot` not found: install graphviz (apt-get install graphviz)")
    DIAGRAMS_DIR.mkdir(exist_ok=True)
    DOT_PATH.write_text(dot)
    svg = subprocess.run(["dot", "-Tsvg"], input=dot, capture_output=True, text=True, check=True).stdout
    marker = f"<!-- rmini source-sha256: {dot_hash(dot)} -->\n"
    SVG_PATH.write_text(svg.replace("<svg", marker + "<svg", 1))
    return DOT_PATH, SVG_PATH


def check() -> list[str]:
    """Problems with the committed pictures (empty when they are current)."""
    dot = simulation_dot()
    problems = []
    if not DOT_PATH.exists() or DOT_PATH.read_text() != dot:
        problems.append(f"{DOT_PATH} is out of date")
    if not SVG_PATH.exists() or svg_source_hash(SVG_PATH.read_text()) != dot_hash(dot):
        problems.append(f"{SVG_PATH} was not rendered from the current diagram")
    return problems
