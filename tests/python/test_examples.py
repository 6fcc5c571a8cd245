"""The examples in examples/python run and print what they promise; the README's Python example works."""
import json
import os
import re
import subprocess
import sys

from conftest import SOURCE_DIR

EXAMPLES = SOURCE_DIR / "examples" / "python"


def run(args, **kw):
    p = subprocess.run([sys.executable] + [str(a) for a in args], capture_output=True, text=True, env=os.environ, **kw)
    assert p.returncode == 0, p.stdout + p.stderr
    return p.stdout


def test_paper_separations(tmp_path):
    out = run([EXAMPLES / "paper_separations.py", "--out", tmp_path / "run"])
    png = tmp_path / "run" / "separations.png"
    assert png.exists() and png.stat().st_size > 10000
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    # the paper world's figures (docs/controllers.md: settle 17.03 / 20.57 s with the slip-aware EKF after the traction change, docs/estimation.md)
    assert re.search(r"r1-r2: final error \d\.\d\d mm, settled at 17\.03 s", out), out
    assert re.search(r"r2-r3: final error \d\.\d\d mm, settled at 20\.57 s", out), out


def test_compare_with_nash(tmp_path):
    out = run([EXAMPLES / "compare_with_nash.py", "--out", tmp_path])
    assert "nash_dmpc" in out and "arc_follower" in out
    lines = {line.split("  ")[1].strip(): line for line in out.splitlines() if line.startswith("  ")}
    # the Nash DMPC's figures (docs/controllers.md) and the follower's, which are the C++ plug-in's
    # (docs/controllers.md, "The example": settled at 3.40 / 3.23 s after the traction change, RMS 1.5 / 1.3 mm)
    assert "17.03 / 20.57" in lines["settle [s]"] and "3.40 / 3.23" in lines["settle [s]"], out
    assert "2.0 / 5.2" in lines["RMS last 10 s [mm]"] and "1.5 / 1.3" in lines["RMS last 10 s [mm]"], out
    assert lines["verdict"].count("converged") == 2


def test_readme_example(tmp_path):
    """The README's Python section, pasted into an interpreter in the source tree."""
    text = (SOURCE_DIR / "README.md").read_text()
    block = re.search(r"## Python\n.*?```python\n(.*?)```", text, re.S)
    assert block, "README.md has no '## Python' section with a python code block"
    code = block.group(1)
    assert len(code.strip().splitlines()) <= 10
    out = run(["-c", code], cwd=SOURCE_DIR)
    assert out.strip(), "the README example prints nothing"


def test_readme_path_world(tmp_path, cli):
    """The README's path world (section 'Formations along paths'), saved where its first line says, runs
    and gives the figures the README states after it."""
    text = (SOURCE_DIR / "README.md").read_text()
    block = re.search(r"### Formations along paths\n.*?```yaml\n(# (worlds/\w+\.yaml)[^\n]*\n.*?)```", text, re.S)
    assert block, "README.md's 'Formations along paths' has no yaml block starting '# worlds/NAME.yaml'"
    world = tmp_path / block.group(2)  # beside a models/ folder, so that its ../models/ URDF paths resolve
    world.parent.mkdir()
    (tmp_path / "models").symlink_to(SOURCE_DIR / "models")
    world.write_text(block.group(1))
    p = subprocess.run([cli, "run", str(world), "--out", str(tmp_path / "run"), "--progress", "off"],
                       capture_output=True, text=True)
    assert p.returncode == 0, p.stdout + p.stderr
    s = json.loads((tmp_path / "run" / "summary.json").read_text())
    f = s["edges"][0]["formation_error_m"]
    stated = re.search(r"converged, the edge\s+settled below 1 cm at ([\d.]+) s, ([\d.]+) mm RMS", text)
    assert stated, "README.md no longer states the path world's figures"
    assert s["verdict"]["status"] == "converged", s["verdict"]
    assert f"{f['settle_time_s']:.1f}" == stated.group(1) and f"{1e3 * f['rms_last_10s']:.1f}" == stated.group(2), f
