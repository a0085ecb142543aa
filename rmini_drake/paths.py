"""Where the project's data files live (the package is installed editable from the repo)."""

from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parent.parent
MODELS_DIR = REPO_ROOT / "models"
SCENARIOS_DIR = REPO_ROOT / "scenarios"
DIAGRAMS_DIR = REPO_ROOT / "diagrams"

ROBOT_DESCRIPTION_YAML = MODELS_DIR / "r_mini.yaml"
ROBOT_URDF = MODELS_DIR / "r_mini.urdf"
