"""Where the package's data files live: the robot models ship inside the package.

Nothing here depends on a source checkout: an installed (non-editable) package finds its
models next to its code. Scenario files are the user's, passed by path.
"""

from __future__ import annotations

from pathlib import Path

MODELS_DIR = Path(__file__).resolve().parent / "models"
ROBOT_DESCRIPTION_YAML = MODELS_DIR / "r_mini.yaml"
ROBOT_URDF = MODELS_DIR / "r_mini.urdf"


def resolve_robot_model(text: str, relative_to: Path) -> Path | None:
    """A scenario's `robot_model`: an absolute path, a path relative to the scenario's
    folder, or the name of a packaged model (`r_mini.urdf`); None when none is a file."""
    path = Path(text)
    candidates = [path] if path.is_absolute() else [Path(relative_to) / path, MODELS_DIR / path]
    if not path.is_absolute() and path.parts[:1] == ("models",):  # the old repo-relative spelling
        candidates.append(MODELS_DIR / Path(*path.parts[1:]))
    return next((c for c in candidates if c.is_file()), None)
