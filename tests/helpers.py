"""Running the real `rmini` command in a subprocess, as a user would."""

import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent


def run_rmini(*args, timeout=600):
    return subprocess.run([sys.executable, "-m", "rmini_drake.cli", *map(str, args)], capture_output=True,
                          text=True, timeout=timeout, cwd=REPO)
