"""AccumBuffer and TBuffer against the command's `accumcl accum` (bit for bit) and simple arithmetic."""

import numpy as np
import pytest

import accumcl

W, H = 13, 7


@pytest.fixture(scope="module")
def images(tmp_path_factory):
    """Three 4-channel float images (values in [-0.2, 1.3], some negative and above 1) as arrays and EXR files."""
    d = tmp_path_factory.mktemp("accum")
    rng = np.random.default_rng(7)
    out = []
    for i in range(3):
        a = rng.uniform(-0.2, 1.3, size=(H, W, 4)).astype(np.float32)
        path = d / f"in{i}.exr"
        accumcl.write_image(str(path), a)
        np.testing.assert_array_equal(accumcl.read_image(str(path)), a)  # EXR float32 keeps them exactly
        out.append((a, path))
    return d, out


# (op, value, image index or None) sequences, as the command's OP words.
SEQUENCES = [
    [("clear", 0.0, None), ("accum", 0.25, 0), ("accum", 0.5, 1), ("accum", 0.25, 2), ("return", 1.0, None)],
    [("load", 0.7, 0), ("accum", -0.3, 1), ("mult", 1.5, None), ("add", 0.1, None), ("return", 0.8, None),
     ("accum", 0.4, 2), ("return", 1.0, None)],
    [("clear", 0.5, None), ("accum", 1.9, 0), ("accum", 1.7, 1), ("mult", -2.0, None), ("return", 1.0, None)],
]
FORMATS = [
    dict(color="fp32", accum="fp32"),
    dict(color="fp32", accum="fp64"),
    dict(color="fp32", accum="fp32c"),
    dict(color="fp32", accum="fp16"),
    dict(color="unorm8", accum="snorm16", overflow="wrap"),
    dict(color="unorm8", accum="snorm16", overflow="saturate"),
    dict(color="fp32", accum="snorm16"),
    dict(color="unorm8", accum="fp32"),
]


def python_ops(buf, seq, ims):
    returns = []
    for op, v, i in seq:
        if op == "clear":
            buf.clear(v)
        elif op in ("load", "accum"):
            getattr(buf, op)(v, ims[i][0])
        elif op == "add":
            buf.add(v)
        elif op == "mult":
            buf.mult(v)
        else:
            returns.append(buf.return_(v))
    return returns


@pytest.mark.parametrize("fmt", FORMATS, ids=lambda f: "-".join(f.values()))
def test_ops_equal_the_command(cli, images, device, fmt):
    # The three sequences one after the other (each begins with CLEAR or LOAD), in one command.
    d, ims = images
    ops = [op for seq in SEQUENCES for op in seq]
    words, outs = [], []
    for k, (op, v, i) in enumerate(ops):
        if op in ("load", "accum"):
            words.append(f"{op}:{v!r}:{ims[i][1]}")
        elif op == "return":
            out = d / f"out-{'-'.join(fmt.values())}-{k}.exr"
            outs.append(out)
            words.append(f"return:{v!r}:{out}")
        else:
            words.append(f"{op}:{v!r}")
    opts = [w for k, v in fmt.items() for w in ("--" + k, v)]
    cli("accum", *opts, "--channels", "4", *words)
    buf = accumcl.AccumBuffer(W, H, 4, device=device, **fmt)
    got = python_ops(buf, ops, ims)
    assert len(got) == len(outs) == 4
    for g, o in zip(got, outs):
        ref = accumcl.read_image(str(o))
        assert g.shape == (H, W, 4) and g.dtype == np.float32
        np.testing.assert_array_equal(g.view(np.uint32), ref.view(np.uint32))


def test_fp32_accumulation_is_the_weighted_sum(images, device):
    _, ims = images
    buf = accumcl.AccumBuffer(W, H, 4, device=device)
    buf.clear()
    for (a, _), w in zip(ims, (0.25, 0.5, 0.25)):
        buf.accum(w, a)
    got = buf.return_()
    want = (np.float32(0.25) * ims[0][0] + np.float32(0.5) * ims[1][0]) + np.float32(0.25) * ims[2][0]
    np.testing.assert_array_equal(got, want)  # the same float32 operations in the same order
    np.testing.assert_array_equal(buf.values(), want.astype(np.float64))


def test_snorm16_is_mesas_integer_arithmetic(device):
    # One grey level through LOAD/ACCUM: Mesa adds (int16)trunc(c*w*32767) and RETURN gives acc/32767.
    c = np.full((1, 1, 1), 200 / 255, np.float32)
    buf = accumcl.AccumBuffer(1, 1, 1, color="unorm8", accum="snorm16", device=device)
    buf.load(0.5, c)
    buf.accum(0.25, c)
    raw = np.frombuffer(buf.raw(), np.int16)
    step = lambda w: int(np.float32(np.float32(200 / 255) * np.float32(w)) * np.float32(32767))  # noqa: E731
    assert raw.tolist() == [step(0.5) + step(0.25)]


def test_grey_images_and_extra_channels(device):
    buf = accumcl.AccumBuffer(4, 3, 1, device=device)
    grey = np.linspace(0, 1, 12, dtype=np.float32).reshape(3, 4)
    buf.load(1.0, grey)  # (height, width) for one channel
    np.testing.assert_array_equal(buf.return_()[..., 0], grey)
    rgba = np.stack([grey, 1 - grey, grey], axis=-1)
    buf.load(1.0, rgba)  # the first channel of a 3-channel image, as the command takes a file
    np.testing.assert_array_equal(buf.return_()[..., 0], grey)
    with pytest.raises(accumcl.InputError, match=r"load: shape \(4, 3\), expected \(3, 4, channels\)"):
        buf.load(1.0, grey.T)
    with pytest.raises(accumcl.InputError, match="accum: 'inf' is not a finite number"):
        buf.accum(float("inf"))
    with pytest.raises(accumcl.InputError, match="beyond float range"):
        buf.add(1e39)


def test_tbuffer_averages_its_sub_buffers(device):
    m = 4
    tb = accumcl.TBuffer(5, 2, 3, samples=m, device=device)
    rng = np.random.default_rng(1)
    frames = [rng.uniform(0, 1, (2, 5, 3)).astype(np.float32) for _ in range(m)]
    for i, f in enumerate(frames):
        tb.commit(i, f)
    q = tb.sub_buffers()
    assert q.shape == (m, 2, 5, 3) and q.dtype == np.uint8
    # Each sub-buffer is its frame rounded to 8 bits (Mesa's float_to_ubyte: round to nearest).
    np.testing.assert_array_equal(q, np.stack([np.floor(f.astype(np.float64) * 255 + 0.5) for f in frames]))
    out = tb.scanout()
    assert np.abs(out - q.mean(axis=0) / 255).max() <= 0.5 / 255 + 1e-7
    with pytest.raises(accumcl.InputError, match="2, 4 or 8"):
        accumcl.TBuffer(5, 2, 3, samples=3, device=device)
