"""Shared fixtures of the Python tests (pytest, run by CTest under the label `python`): the source tree,
the formsim CLI, the in-tree example plug-in, and small worlds written into a temporary folder."""
import os
import pathlib
import sys

import pytest

SOURCE_DIR = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(SOURCE_DIR / "examples" / "python"))  # arc_follower for the controller tests

import formsim  # noqa: E402  (PYTHONPATH=build/python, set by tests/python/CMakeLists.txt)

PAPER = SOURCE_DIR / "worlds" / "paper_three_robots.yaml"
KINEMATIC = SOURCE_DIR / "worlds" / "paper_three_robots_kinematic.yaml"


@pytest.fixture(scope="session")
def cli():
    """The formsim command of this build tree (FORMSIM_CLI)."""
    path = os.environ.get("FORMSIM_CLI")
    if not path:
        pytest.skip("FORMSIM_CLI is not set (run the tests through ctest)")
    return path


@pytest.fixture(scope="session")
def plugin_library():
    """The example plug-in examples/controllers/proportional_follower.cpp built in tree."""
    path = os.environ.get("FORMSIM_TEST_PLUGIN")
    if not path or not os.path.exists(path):
        pytest.skip("FORMSIM_TEST_PLUGIN is not built")
    return path


def write_world(folder, base, name, replace=(), append=""):
    """A copy of world `base` in `folder` (URDF paths made absolute), with text replacements and extra
    YAML appended. Returns its path."""
    text = pathlib.Path(base).read_text()
    text = text.replace("../models/", str(SOURCE_DIR / "models") + "/")
    for old, new in replace:
        assert old in text, f"{old!r} not in {base}"
        text = text.replace(old, new)
    path = pathlib.Path(folder) / name
    path.write_text(text + append)
    return str(path)


@pytest.fixture
def short_paper(tmp_path):
    """The paper's world in Bullet, cut to 3 s (fast)."""
    return write_world(tmp_path, PAPER, "short_paper.yaml", [("duration: 45.0", "duration: 3.0")])


@pytest.fixture(scope="session")
def paper_world():
    return formsim.load_world(str(PAPER))
