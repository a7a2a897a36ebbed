"""Exceptions: InputError (a ValueError) with the command's one line for each class of bad input,
DeviceError for OpenCL failures, RuntimeError for I/O."""

import json
import os
import shutil
import subprocess
import sys

import numpy as np
import pytest

import accumcl
from conftest import BUILD, EXAMPLES, ROOT

STAR = str(EXAMPLES / "star.json")


def command_line(cli, *args):
    p = cli(*args, check=False)
    assert p.returncode == 2, p.stderr
    line = p.stderr.strip().splitlines()[-1]
    assert line.startswith("accumcl: ")
    return line[len("accumcl: "):]


@pytest.mark.parametrize("options,words", [
    (dict(filter="gaussian:sigma=-1"), ["--filter", "gaussian:sigma=-1"]),
    (dict(filter="nosuch"), ["--filter", "nosuch"]),
    (dict(samples=0), ["--samples", "0"]),
    (dict(samples="auto:x"), ["--samples", "auto:x"]),
    (dict(weighting="weighed"), ["--weighting", "weighed"]),
    (dict(points="halton"), ["--points", "halton"]),
    (dict(seed=-1), ["--seed", "-1"]),
    (dict(accum="fp8"), ["--accum", "fp8"]),
    (dict(color="rgb565"), ["--color", "rgb565"]),
    (dict(hardware="tbuffer:3"), ["--hardware", "tbuffer:3"]),
    (dict(hardware="tbuffer:4", samples=4, filter="triangle"),
     ["--hardware", "tbuffer:4", "--samples", "4", "--filter", "triangle"]),  # weighted on a T-buffer
    (dict(integrate="magic"), ["--integrate", "magic"]),
    (dict(joint=True, spatial_samples=4), ["--joint", "--spatial-samples", "4"]),
    (dict(max_samples=10), ["--max-samples", "10"]),
    (dict(rolling_shutter=1e9), ["--rolling-shutter", "1000000000.0"]),
    (dict(shutter_offset=float("nan")), ["--shutter-offset", "nan"]),
    (dict(channels=5), ["--channels", "5"]),
])
def test_render_options_give_the_commands_line(cli, tmp_path, options, words):
    expected = command_line(cli, "render", STAR, "--out", tmp_path / "x.exr", *words)
    with pytest.raises(accumcl.InputError) as e:
        accumcl.render(STAR, **options)
    assert str(e.value) == expected
    assert isinstance(e.value, ValueError)


@pytest.mark.parametrize("text", [
    '{"width": 64, "height": 64, "objects": [{"type": "star", "center": [1, 2], "radius": "big"}]}',
    '{"width": 64, "height": 64, "objects": [{"type": "teapot"}]}',
    '{"width": 64, "height": 64, "colour": [1, 1, 1], "objects": []}',
    '{"width": -3, "height": 64, "objects": []}',
    '{"width": 64, "height": 64, "objects": [',
])
def test_bad_scenes_give_the_commands_line(cli, tmp_path, text):
    path = tmp_path / "bad.json"
    path.write_text(text)
    expected = command_line(cli, "render", path, "--out", tmp_path / "x.exr")
    with pytest.raises(accumcl.InputError) as e:
        accumcl.Scene.load(str(path))
    assert str(e.value) == expected
    try:
        d = json.loads(text)
    except ValueError:
        return
    with pytest.raises(accumcl.InputError) as e:
        accumcl.Scene.from_dict(d, name=str(path))
    assert str(e.value) == expected


def test_missing_scene_and_frames(cli, tmp_path):
    missing = tmp_path / "none.json"
    expected = command_line(cli, "render", missing, "--out", tmp_path / "x.exr")
    with pytest.raises(accumcl.InputError, match="none.json") as e:
        accumcl.Scene.load(str(missing))
    assert str(e.value) == expected
    expected = command_line(cli, "render", EXAMPLES / "wagon_wheel.json", "--out", tmp_path / "x.####.exr",
                            "--frames", "5-2")
    with pytest.raises(accumcl.InputError) as e:
        next(accumcl.render_frames(str(EXAMPLES / "wagon_wheel.json"), "5-2"))
    assert str(e.value) == expected


def test_schedule_and_accum_options(cli):
    assert str(pytest.raises(accumcl.InputError, accumcl.schedule, "box", samples=20_000_000).value) == \
        command_line(cli, "schedule", "--filter", "box", "--samples", "20000000")
    assert str(pytest.raises(accumcl.InputError, accumcl.schedule, "box", frame=2**40).value) == \
        command_line(cli, "schedule", "--filter", "box", "--samples", "16", "--frame", str(2**40))
    assert str(pytest.raises(accumcl.InputError, accumcl.AccumBuffer, 4, 4, accum="fp8").value) == \
        command_line(cli, "accum", "--accum", "fp8", "clear:0")
    assert str(pytest.raises(accumcl.InputError, accumcl.AccumBuffer, 4, 4, overflow="clamp").value) == \
        command_line(cli, "accum", "--overflow", "clamp", "clear:0")


def test_device_index_and_types(cli, tmp_path):
    expected = command_line(cli, "render", STAR, "--out", tmp_path / "x.exr", "--device", "99")
    with pytest.raises(accumcl.InputError) as e:
        accumcl.Device(99)
    assert str(e.value) == expected
    with pytest.raises(TypeError):
        accumcl.render(STAR, device="0")
    with pytest.raises(TypeError, match="unexpected keyword argument 'sample'"):
        accumcl.render(STAR, sample=4)


def test_bad_arrays():
    with pytest.raises(accumcl.InputError, match=r"image: expected an array of shape .*got shape \(4,\)"):
        accumcl.write_image("/tmp/never.exr", np.zeros(4))
    with pytest.raises(accumcl.InputError, match="expected an array of numbers"):
        accumcl.AccumBuffer(2, 2, 1).load(1.0, [["a", "b"], ["c", "d"]])


def test_io_failure_is_runtime_error():
    with pytest.raises(RuntimeError, match="write failed") as e:
        accumcl.write_image("/proc/accumcl-test.exr", np.zeros((2, 2, 1), np.float32))
    assert not isinstance(e.value, ValueError)
    with pytest.raises(accumcl.InputError, match="unknown image extension"):
        accumcl.write_image("/tmp/x.bogus", np.zeros((2, 2, 1), np.float32))


def test_kernel_build_failure_is_device_error(tmp_path):
    # A broken kernel source (ACCUMCL_KERNEL_DIR) fails to build: DeviceError, with the compiler's log.
    kernels = tmp_path / "kernels"
    shutil.copytree(ROOT / "kernels", kernels)
    with open(kernels / "accum.cl", "a") as f:
        f.write("\nthis is not OpenCL C;\n")
    env = dict(os.environ, ACCUMCL_KERNEL_DIR=str(kernels), ACCUMCL_CACHE_DIR="", PYTHONPATH=str(BUILD / "python"))
    code = ("import accumcl\n"
            "try:\n    accumcl.AccumBuffer(4, 4)\n"
            "except accumcl.DeviceError as e:\n    assert isinstance(e, RuntimeError)\n"
            "    print('DeviceError:', str(e).splitlines()[0])\n")
    p = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    assert p.stdout.startswith("DeviceError:"), p.stdout
