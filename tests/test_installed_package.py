"""The installed package holds the product: a non-editable `pip install .` into a fresh
virtual environment runs `rmini model check` and a 2-second `rmini run`, from a folder
that is not the checkout (no repository-relative paths).

pip's cache is reused (the default cache, which `make` warmed), so the install costs an
unpack, not a download. Set RMINI_SKIP_INSTALL_TEST=1 to skip it while iterating.
"""

import os
import shutil
import subprocess
import sys

import pytest
from helpers import REPO

pytestmark = pytest.mark.skipif(os.environ.get("RMINI_SKIP_INSTALL_TEST") == "1",
                                reason="RMINI_SKIP_INSTALL_TEST=1")


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    root = tmp_path_factory.mktemp("installed")
    source = root / "source"  # a copy: the build writes build/ and *.egg-info into its source folder
    source.mkdir()
    for name in ("pyproject.toml", "README.md"):
        shutil.copy(REPO / name, source / name)
    shutil.copytree(REPO / "rmini_drake", source / "rmini_drake",
                    ignore=shutil.ignore_patterns("__pycache__", "*.egg-info"))
    venv = root / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
    python = venv / "bin" / "python"
    result = subprocess.run([str(python), "-m", "pip", "install", "--quiet", str(source)],
                            capture_output=True, text=True, timeout=1800)
    assert result.returncode == 0, result.stderr[-3000:]
    shutil.rmtree(source)  # the installed package must not need it
    elsewhere = root / "elsewhere"
    elsewhere.mkdir()
    return venv / "bin" / "rmini", elsewhere


def test_the_install_is_not_editable(installed):
    rmini, elsewhere = installed
    python = rmini.parent / "python"
    result = subprocess.run([str(python), "-c", "import rmini_drake; print(rmini_drake.__file__)"],
                            capture_output=True, text=True, cwd=elsewhere, check=True)
    assert "site-packages" in result.stdout and str(REPO) not in result.stdout


def test_model_check_runs_from_the_installed_package(installed):
    rmini, elsewhere = installed
    result = subprocess.run([str(rmini), "model", "check"], capture_output=True, text=True, cwd=elsewhere,
                            timeout=600)
    assert result.returncode == 0, result.stdout + result.stderr


def test_a_two_second_run_writes_its_summary(installed):
    rmini, elsewhere = installed
    result = subprocess.run([str(rmini), "run", str(REPO / "scenarios" / "seed_dynamic_50.yaml"), "--duration", "2",
                             "--no-progress", "--no-replay", "--output", "out"],
                            capture_output=True, text=True, cwd=elsewhere, timeout=600)
    assert result.returncode == 0, result.stdout + result.stderr
    assert (elsewhere / "out" / "summary.json").is_file()
