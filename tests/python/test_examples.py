"""examples/python/ run (quick settings, matplotlib's Agg backend) and write their plots."""

import os
import subprocess
import sys

import pytest

from conftest import BUILD, EXAMPLES

pytest.importorskip("matplotlib")


@pytest.mark.parametrize("script,args", [("fence_contrast.py", ["--speeds", "4"]),
                                         ("weighted_vs_importance.py", ["--quick"])])
def test_example_runs(tmp_path, script, args):
    out = tmp_path / (script[:-3] + ".png")
    env = dict(os.environ, MPLBACKEND="Agg", PYTHONPATH=str(BUILD / "python"))
    p = subprocess.run([sys.executable, str(EXAMPLES / "python" / script), str(out), *args], env=env, cwd=tmp_path,
                       capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert f"wrote {out}" in p.stdout
