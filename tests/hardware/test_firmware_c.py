"""Builds the C firmware reference with `cc` and runs its host unit tests against the shared vectors."""

import shutil
import subprocess

import pytest
from helpers import REPO as REPO_ROOT

FIRMWARE = REPO_ROOT / "hardware" / "firmware"
SOURCES = ["rmini_crc16.c", "rmini_cobs.c", "rmini_protocol.c", "rmini_arm.c", "test/test_rmini.c"]
FLAGS = ["-std=c99", "-O2", "-Wall", "-Wextra", "-Wpedantic", "-Wconversion", "-Wsign-conversion",
         "-Wshadow", "-Werror"]


@pytest.fixture(scope="module")
def compiler():
    cc = shutil.which("cc")
    if cc is None:
        pytest.fail("no C compiler `cc` on PATH: the firmware reference tests need one (apt-get install gcc)")
    return cc


def build(compiler, tmp_path, extra=()):
    binary = tmp_path / "test_rmini"
    result = subprocess.run([compiler, *FLAGS, *extra, "-I", str(FIRMWARE), "-o", str(binary),
                             *[str(FIRMWARE / s) for s in SOURCES], "-lm"],
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    return binary


def test_c_reference_compiles_warning_free_and_passes_its_tests(compiler, tmp_path):
    binary = build(compiler, tmp_path)
    result = subprocess.run([str(binary)], capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stdout + result.stderr
    assert ", 0 failures" in result.stdout
    checks = int(result.stdout.split("tests: ")[1].split(" checks")[0])
    assert checks > 300  # every vector was checked, not an empty run


def test_c_reference_is_clean_under_address_and_undefined_behaviour_sanitizers(compiler, tmp_path):
    probe = subprocess.run([compiler, "-fsanitize=address,undefined", "-x", "c", "-",
                            "-o", str(tmp_path / "p")], input="int main(void){return 0;}",
                           capture_output=True, text=True, timeout=60)
    if probe.returncode != 0:
        pytest.skip("this compiler has no sanitizer runtime")
    binary = build(compiler, tmp_path, ["-g", "-fsanitize=address,undefined", "-fno-sanitize-recover=all"])
    result = subprocess.run([str(binary)], capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stdout + result.stderr


def test_firmware_sources_use_no_heap(compiler):
    for path in FIRMWARE.glob("rmini_*.c"):
        text = path.read_text()
        for word in ("malloc", "calloc", "realloc", "free(", "printf"):
            assert word not in text, f"{path.name} uses {word}"
