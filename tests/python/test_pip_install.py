"""`pip install .` in a fresh virtual environment, then `import accumcl` and a render (the README's
commands). Minutes on 2 cores (the library is compiled again for the wheel), so it runs where
ACCUMCL_PIP_TEST=1 (.ci/run sets it); it needs PyPI for scikit-build-core and is skipped, saying so,
when PyPI cannot be reached."""

import os
import subprocess
import sys

import pytest

from conftest import ROOT

pytestmark = pytest.mark.skipif(os.environ.get("ACCUMCL_PIP_TEST") != "1",
                                reason="ACCUMCL_PIP_TEST=1 runs the pip install test (.ci/run sets it)")


def test_pip_install_then_import(tmp_path):
    venv = tmp_path / "venv"
    subprocess.run(["/usr/bin/python3", "-m", "venv", "--system-site-packages", str(venv)], check=True, timeout=120)
    pip = [str(venv / "bin" / "python"), "-m", "pip"]
    probe = subprocess.run([*pip, "download", "--no-deps", "-d", str(tmp_path / "probe"), "scikit-build-core"],
                           capture_output=True, text=True, timeout=120)
    if probe.returncode != 0:
        pytest.skip("PyPI is unreachable (pip download scikit-build-core failed): `pip install .` not tested: "
                    + probe.stderr.strip().splitlines()[-1])
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "ACCUMCL_BUILD_DIR")}
    p = subprocess.run([*pip, "install", str(ROOT)], capture_output=True, text=True, timeout=1800, env=env)
    assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-3000:]
    code = ("import accumcl; print(accumcl.__file__); "
            f"print(accumcl.render(accumcl.Scene.load({str(ROOT / 'examples' / 'star.json')!r})).shape)")
    p = subprocess.run([str(venv / "bin" / "python"), "-c", code], capture_output=True, text=True, cwd=tmp_path,
                       timeout=300, env=env)
    assert p.returncode == 0, p.stderr
    where, shape = p.stdout.splitlines()
    assert where.startswith(str(venv)) and shape == "(256, 256, 1)"
