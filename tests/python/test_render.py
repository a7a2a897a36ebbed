"""accumcl.render against `accumcl render`'s EXR, bit for bit: every example scene, both integrators, and
the options that change the arithmetic."""

import numpy as np
import pytest

import accumcl
from conftest import EXAMPLES

SCENES = sorted(EXAMPLES.glob("*.json"))


def cli_words(options):
    words = []
    for k, v in options.items():
        if v is True:
            words.append("--" + k)
        elif v is not False:
            words += ["--" + k.replace("_", "-"), str(v)]
    return words


def check_equal(cli, tmp_path, scene_path, frame, **options):
    out = tmp_path / f"{scene_path.stem}.{frame}.exr"
    p = cli("render", scene_path, "--out", out, "--frames", frame, "--quiet", *cli_words(options), check=False)
    if p.returncode == 2:  # refused: the package refuses with the same line
        with pytest.raises(accumcl.InputError) as e:
            accumcl.render(accumcl.Scene.load(str(scene_path)), frame, **options)
        assert "accumcl: " + str(e.value) == p.stderr.strip().splitlines()[-1]
        return None
    assert p.returncode == 0, p.stderr
    ref = accumcl.read_image(str(out))
    got = accumcl.render(accumcl.Scene.load(str(scene_path)), frame, **options)
    assert got.dtype == np.float32 and got.shape == ref.shape
    np.testing.assert_array_equal(got.view(np.uint32), ref.view(np.uint32))
    return got


@pytest.mark.filterwarnings("ignore::accumcl.Note")
@pytest.mark.parametrize("integrate", ["passes", "exact"])
@pytest.mark.parametrize("scene", SCENES, ids=lambda p: p.stem)
def test_every_example_scene(cli, tmp_path, scene, integrate):
    s = accumcl.Scene.load(str(scene))
    first, last = s.frames
    frame = min(first + 1, last)
    got = check_equal(cli, tmp_path, scene, frame, samples=2, spatial_samples=1, integrate=integrate)
    if got is not None:
        assert got.shape == (s.height, s.width, s.channels)


@pytest.mark.filterwarnings("ignore::accumcl.Note")
@pytest.mark.parametrize("scene,options", [
    ("star.json", {}),  # every default: box, 16 passes, 16 spatial samples
    ("star.json", dict(integrate="exact")),
    ("picket_fence.json", dict(filter="gaussian:sigma=0.4", samples=8, fused=True)),
    ("picket_fence.json", dict(filter="triangle", samples=4, weighting="importance", hardware="tbuffer:4")),
    ("picket_fence.json", dict(filter="mitchell", samples=6, color="unorm8", accum="snorm16", full=True)),
    ("wagon_wheel.json", dict(filter="catmull-rom", samples=5, points="sobol", seed=9, accum="fp16")),
    ("wagon_wheel.json", dict(samples="auto:0.01", max_samples=64, spatial_samples=4)),
    ("rolling_shutter.json", dict(filter="gaussian", samples=3, rolling_shutter=0.5, joint=True, shutter_offset=0.25)),
], ids=lambda x: x if isinstance(x, str) else "-".join(f"{k}={v}" for k, v in x.items()) or "defaults")
def test_options(cli, tmp_path, scene, options):
    s = accumcl.Scene.load(str(EXAMPLES / scene))
    assert check_equal(cli, tmp_path, EXAMPLES / scene, s.frames[1], **options) is not None


def test_from_dict_equals_the_file(tmp_path, device):
    import json

    d = json.loads((EXAMPLES / "star.json").read_text())
    a = accumcl.render(accumcl.Scene.from_dict(d), samples=4, spatial_samples=1, device=device)
    b = accumcl.render(str(EXAMPLES / "star.json"), samples=4, spatial_samples=1, device=device)
    np.testing.assert_array_equal(a, b)


def test_still_scene_rows_top_first_channels_last(device):
    # A still red square in the top-left corner of a 8x4 frame: rows run top to bottom, channels last.
    d = {"width": 8, "height": 4, "frames": [0, 0], "background": [0, 0, 1],
         "objects": [{"type": "polygon", "points": [[0, 0], [2, 0], [2, 2], [0, 2]], "color": [1, 0, 0],
                      "motion": {}}]}
    img = accumcl.render(accumcl.Scene.from_dict(d), samples=1, spatial="box:width=1", spatial_samples=1, device=device)
    assert img.shape == (4, 8, 3)
    np.testing.assert_array_equal(img[0, 0], [1, 0, 0])
    np.testing.assert_array_equal(img[3, 7], [0, 0, 1])
    np.testing.assert_array_equal(img[:2, :2, 0], np.ones((2, 2)))


def test_render_frames_is_render_per_frame(device):
    scene = accumcl.Scene.load(str(EXAMPLES / "wagon_wheel.json"))
    seen, progress = [], []
    for k, img in accumcl.render_frames(scene, (2, 4), samples=2, spatial_samples=1, device=device,
                                        progress=lambda d, t: progress.append((d, t))):
        seen.append(k)
        np.testing.assert_array_equal(img, accumcl.render(scene, k, samples=2, spatial_samples=1, device=device))
    assert seen == [2, 3, 4]
    assert progress == [(0, 3), (1, 3), (2, 3), (3, 3)]
    assert [k for k, _ in accumcl.render_frames(scene, "5-6", samples=1, device=device)] == [5, 6]


def test_renderer_reuse_and_schedule(device):
    r = accumcl.Renderer(str(EXAMPLES / "star.json"), filter="gaussian", samples=4, device=device)
    assert (r.width, r.height, r.channels) == (256, 256, 1)
    np.testing.assert_array_equal(r.schedule(0), accumcl.schedule("gaussian", samples=4))
    assert accumcl.Renderer(str(EXAMPLES / "star.json"), integrate="exact", device=device).schedule(0) is None


def test_progress_takes_a_tqdm_like_bar(device):
    class Bar:
        n, total, refreshed = 0, None, 0

        def update(self, k=1):
            self.n += k

        def refresh(self):
            self.refreshed += 1

    bar = Bar()
    accumcl.render(str(EXAMPLES / "star.json"), samples=3, spatial_samples=1, device=device, progress=bar)
    assert (bar.n, bar.total) == (3, 3) and bar.refreshed == 2
