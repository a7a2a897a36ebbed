"""accumcl.schedule: the definition (docs/schedules.md) and the command's CSV, value for value."""

import csv
import io

import numpy as np
import pytest

import accumcl


def cli_schedule(cli, *args):
    rows = list(csv.DictReader(io.StringIO(cli("schedule", *args).stdout)))
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0] if k != "index"}


def test_weighted_grid_is_the_definition():
    n = 8
    s = accumcl.schedule("triangle:radius=1", samples=n)
    assert s.dtype.names == ("t", "weight", "dx", "dy", "lu", "lv")
    u = (np.arange(n) + 0.5) / n
    t = -1 + 2 * u
    np.testing.assert_allclose(s["t"], t, rtol=0, atol=1e-15)
    h = 1 - np.abs(t)
    np.testing.assert_allclose(s["weight"], h / h.sum(), rtol=1e-14)
    assert not s["dx"].any() and not s["dy"].any() and not s["lu"].any()


def test_importance_weights_are_equal_for_a_positive_filter():
    s = accumcl.schedule("gaussian", samples=16, weighting="importance", points="sobol", seed=3)
    np.testing.assert_array_equal(s["weight"], np.full(16, 1 / 16))
    g = accumcl.Filter("gaussian")
    assert np.all(np.abs(s["t"]) <= g.radius)


@pytest.mark.parametrize("args", [
    dict(filter="box", samples=5),
    dict(filter="gaussian:sigma=0.3", samples=7, weighting="importance", points="jitter", seed=11, frame=4),
    dict(filter="catmull-rom", samples=6, points="sobol", scramble="shift", seed=2, frame=-3, normalize="exact"),
    dict(filter="mitchell", samples=4, points="random", joint=True, spatial="gaussian:sigma=0.7", shutter_offset=0.25),
])
def test_equals_the_command(cli, args):
    words = []
    for k, v in args.items():
        if v is True:
            words.append("--" + k)
        else:
            words += ["--" + k.replace("_", "-"), str(v)]
    ref = cli_schedule(cli, *words)
    filt = args.pop("filter")
    got = accumcl.schedule(accumcl.Filter(filt), **args)
    for k in ("t", "weight", "dx", "dy"):
        np.testing.assert_array_equal(got[k], ref[k], err_msg=k)  # 17 significant digits: exact


def test_comb_is_one_pass_with_a_note():
    with pytest.warns(accumcl.Note, match="comb"):
        s = accumcl.schedule("comb", samples=8)
    assert s.tolist() == [(0.0, 1.0, 0.0, 0.0, 0.0, 0.0)]
