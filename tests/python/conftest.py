"""The pytest suite of the Python package (docs/python.md, "Tests").

It imports the package from the in-tree build, <build>/python (ACCUMCL_BUILD_DIR,
default build/ beside tests/), and runs that build's `accumcl` command as the
reference the package must equal bit for bit. `make test` runs it after ctest.
"""

import os
import pathlib
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
BUILD = pathlib.Path(os.environ.get("ACCUMCL_BUILD_DIR", ROOT / "build")).resolve()
CLI = BUILD / "accumcl"
EXAMPLES = ROOT / "examples"

if not (BUILD / "python" / "accumcl").is_dir():
    raise pytest.UsageError(f"no in-tree Python package under {BUILD}/python: configure with -DACCUMCL_PYTHON=ON "
                            "(the default preset does) and build the _accumcl target")
sys.path.insert(0, str(BUILD / "python"))

import accumcl  # noqa: E402


def run_cli(*args, check=True, env=None):
    """Runs the built command; returns the CompletedProcess (text). check: exit status 0 required."""
    p = subprocess.run([str(CLI), *map(str, args)], capture_output=True, text=True, env=env, timeout=300)
    if check and p.returncode != 0:
        raise AssertionError(f"accumcl {' '.join(map(str, args))} exited {p.returncode}: {p.stderr}")
    return p


@pytest.fixture(scope="session")
def device():
    """The one device every test shares (its programs are built once)."""
    return accumcl.Device()


@pytest.fixture(scope="session")
def cli():
    if not CLI.exists():
        pytest.fail(f"{CLI} is missing: build the accumcl_cli target")
    return run_cli
