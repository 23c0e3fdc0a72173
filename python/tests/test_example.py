"""The README's example runs: from scans to a planned path in one short script."""

import pathlib
import subprocess
import sys

import sightline as sl
from conftest import DATASETS

EXAMPLE = pathlib.Path(__file__).resolve().parents[1] / "examples" / "scans_to_path.py"


def test_example_is_short():
    lines = [line for line in EXAMPLE.read_text().splitlines() if line.strip()]
    assert len(lines) <= 20


def test_example_plans_a_path(tmp_path):
    result = subprocess.run([sys.executable, str(EXAMPLE), str(DATASETS), str(tmp_path)],
                            capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, result.stderr
    assert "success" in result.stdout, result.stdout
    assert (tmp_path / "cell" / "scene.yaml").exists()
    if hasattr(sl, "write_viewer"):
        assert "sightline-viewer" in (tmp_path / "path.html").read_text()
