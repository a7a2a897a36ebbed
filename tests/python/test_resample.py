"""accumcl.resample over files: the weighted sums of its definition and the command's outputs."""

import numpy as np
import pytest

import accumcl

W, H, C = 6, 5, 3


@pytest.fixture(scope="module")
def frames(tmp_path_factory):
    d = tmp_path_factory.mktemp("resample")
    rng = np.random.default_rng(3)
    ims = [rng.uniform(0, 1, (H, W, C)).astype(np.float32) for _ in range(8)]
    for j, a in enumerate(ims):
        accumcl.write_image(str(d / f"in.{j:04d}.exr"), a)
    return d, ims


def test_box_is_the_mean_of_its_taps(frames, device):
    d, ims = frames
    seen = []
    out = accumcl.resample(str(d / "in.####.exr"), 4, 1, "box", device=device,
                           progress=lambda a, b: seen.append((a, b)))
    assert [k for k, _ in out] == [0, 1]
    # Output 1 at t = 1 s: inputs j/4 within half an output frame, j = 2..6, each weighted 1/5,
    # accumulated in float32 in frame order (CLEAR 0, ACCUM w per tap, RETURN 1).
    acc = np.zeros((H, W, C), np.float32)
    for j in range(2, 7):
        acc = acc + np.float32(1 / 5) * ims[j]
    np.testing.assert_array_equal(out[1][1], acc)
    # Output 0 at the sequence's start: the taps that exist (j = 0, 1, 2), renormalised.
    acc = np.zeros((H, W, C), np.float32)
    for j in range(0, 3):
        acc = acc + np.float32(1 / 3) * ims[j]
    np.testing.assert_array_equal(out[0][1], acc)
    assert seen[-1] == (2, 2)


def test_writes_what_the_command_writes(cli, frames, tmp_path, device):
    d, _ = frames
    args = dict(edges="clamp", accum="fp16", shutter_offset=0.25, out_frames=(0, 1))
    written = accumcl.resample(str(d / "in.####.exr"), "4", "1", accumcl.Filter("triangle:radius=0.75"),
                               str(tmp_path / "py.####.exr"), device=device, **args)
    assert written == [0, 1]
    cli("resample", "--in", d / "in.####.exr", "--in-rate", 4, "--out-rate", 1, "--filter", "triangle:radius=0.75",
        "--out", tmp_path / "cli.####.exr", "--edges", "clamp", "--accum", "fp16", "--shutter-offset", 0.25,
        "--out-frames", "0-1", "--quiet")
    for k in written:
        a = accumcl.read_image(str(tmp_path / f"py.{k:04d}.exr"))
        b = accumcl.read_image(str(tmp_path / f"cli.{k:04d}.exr"))
        np.testing.assert_array_equal(a.view(np.uint32), b.view(np.uint32))


def test_errors_are_the_commands(cli, frames, tmp_path):
    d, _ = frames
    p = cli("resample", "--in", d / "in.####.exr", "--in-rate", "0", "--out-rate", 1, "--filter", "box",
            "--out", tmp_path / "x.####.exr", check=False)
    with pytest.raises(accumcl.InputError) as e:
        accumcl.resample(str(d / "in.####.exr"), 0, 1, "box", str(tmp_path / "x.####.exr"))
    assert "accumcl: " + str(e.value) == p.stderr.strip().splitlines()[-1]
    with pytest.raises(accumcl.InputError, match="same files as --in"):
        accumcl.resample(str(d / "in.####.exr"), 4, 1, "box", str(d / "in.%04d.exr"))
