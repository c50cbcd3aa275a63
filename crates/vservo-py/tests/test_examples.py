"""The examples and the walkthrough of docs/python.md run as documented."""
import pathlib
import re
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parents[3]
EXAMPLES = ROOT / "crates" / "vservo-py" / "examples"


def test_ibvs_example_is_short_and_converges():
    path = EXAMPLES / "ibvs_4_points.py"
    code = [l for l in path.read_text().splitlines() if l.strip() and not l.lstrip().startswith(("#", '"""'))]
    assert len(code) <= 10, code
    out = subprocess.run([sys.executable, str(path)], capture_output=True, text=True, check=True).stdout
    m = re.search(r"converged in (\d+) iterations, \|e\| = ([0-9.e+-]+)", out)
    assert m and float(m.group(2)) < 1e-6 and int(m.group(1)) < 1000, out


def test_sweep_example_runs(tmp_path):
    out = subprocess.run(
        [sys.executable, str(EXAMPLES / "sweep_plot.py"), str(tmp_path / "sweep.png")],
        capture_output=True, text=True, check=True,
    ).stdout
    assert "  0 deg  converged" in out and "180 deg  iteration-limit" in out
    assert "wrote" in out or "matplotlib is not installed" in out
    if "wrote" in out:
        assert (tmp_path / "sweep.png").stat().st_size > 1000


def test_walkthrough_of_docs_python_md_runs():
    text = (ROOT / "docs" / "python.md").read_text()
    block = re.search(r"## Walkthrough\n\n```python\n(.*?)```", text, re.S).group(1)
    namespace = {}
    exec(compile(block, "docs/python.md", "exec"), namespace)
    assert namespace["servo"].error_norm < 1e-6
    assert namespace["summary"]["converged"][0]
