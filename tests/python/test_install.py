"""`cmake --install` puts a package that Debian's python3 imports from the prefix alone: it finds the
installed formsim command and shipped worlds, outside the source and build trees."""
import os
import subprocess
import sys

import pytest


def test_installed_package(tmp_path):
    build, cmake = os.environ.get("FORMSIM_BUILD_DIR"), os.environ.get("FORMSIM_CMAKE", "cmake")
    if not build:
        pytest.skip("FORMSIM_BUILD_DIR is not set (run the tests through ctest)")
    prefix = tmp_path / "prefix"
    subprocess.run([cmake, "--install", build, "--prefix", str(prefix)], check=True, capture_output=True)
    site = prefix / "lib" / f"python{sys.version_info.major}.{sys.version_info.minor}" / "dist-packages"
    code = (
        "import formsim, os\n"
        "formsim.set_log_level('warn')\n"
        "from formsim import _paths\n"
        "assert os.path.exists(_paths.CLI), _paths.CLI\n"
        "w = formsim.load_world(formsim.shipped_world('paper_three_robots_kinematic'), overrides={'duration': 1.0})\n"
        "r = formsim.run(w, out='run')\n"
        "print(formsim.__file__, _paths.CLI, r.result['status'], len(r.trace))\n"
    )
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "FORMSIM_CLI")}
    env["PYTHONPATH"] = str(site)
    work = tmp_path / "elsewhere"
    work.mkdir()
    p = subprocess.run([sys.executable, "-c", code], cwd=work, env=env, capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    package, cli, status, rows = p.stdout.split()
    assert package.startswith(str(site)) and cli == str(prefix / "bin" / "formsim")
    assert status == "complete" and int(rows) == 3 * 61  # 1 s at 60 Hz, both ends, 3 robots
