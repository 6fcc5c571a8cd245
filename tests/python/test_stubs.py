"""The committed type stubs python/formsim/_formsim.pyi are what mypy's stubgen makes of this build's
extension (regenerate with tools/python_stubs.sh)."""
import pathlib
import subprocess
import sys

import pytest

import formsim
from conftest import SOURCE_DIR


def test_stubs_are_current(tmp_path):
    pytest.importorskip("mypy.stubgen")  # Debian python3-mypy
    build_python = pathlib.Path(formsim.__file__).parents[1]
    code = f"from mypy.stubgen import main; main(['-m', 'formsim._formsim', '-o', {str(tmp_path)!r}, '--quiet'])"
    subprocess.run([sys.executable, "-c", code], check=True, cwd=build_python)
    fresh = (tmp_path / "formsim" / "_formsim.pyi").read_text()
    committed = (SOURCE_DIR / "python" / "formsim" / "_formsim.pyi").read_text()
    assert committed.split("\n", 1)[1] == fresh, "stale stubs: run bash tools/python_stubs.sh"
    for name in ("Simulation", "load_world", "RobotTask", "Message", "Command"):
        assert name in fresh
