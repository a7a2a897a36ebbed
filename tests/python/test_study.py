"""accumcl.study: the rows of results.csv, the command's sweep, and errors measured independently."""

import csv

import numpy as np
import pytest

import accumcl
from conftest import EXAMPLES

FENCE = EXAMPLES / "picket_fence.json"
OPTIONS = dict(frames=1, filters=["box", "triangle"], weightings="weighted,importance", points=["grid"],
               samples=[1, 4], hardware="accum", repeats=1)
TIMES = {"seconds_median", "seconds_min", "seconds_max", "check"}


@pytest.fixture(scope="module")
def rows(tmp_path_factory, device):
    out = tmp_path_factory.mktemp("study")
    return out, accumcl.study(str(FENCE), out, device=device, **OPTIONS)


def typed(column, text):
    """A CSV field as the rows give it: None when empty, int for counts, float for numbers, else text."""
    if text == "":
        return None
    if column in ("scene", "filter", "weighting", "points", "hardware", "accum", "reference", "path",
                  "reference_key", "check"):
        return text
    if column in ("frame", "samples", "seed", "spatial_samples"):
        return int(text)
    try:
        return float(text)
    except ValueError:
        return text


def read_csv(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def test_rows_are_results_csv(rows):
    out, got = rows
    on_disk = read_csv(out / "results.csv")
    assert got.columns == list(on_disk[0].keys())
    assert len(got) == len(on_disk) == 2 * 2 * 2
    for g, d in zip(got, on_disk):
        assert list(g) == got.columns
        assert g == {c: typed(c, v) for c, v in d.items()}
    assert isinstance(got[0]["frame"], int) and isinstance(got[0]["rmse"], float) and got[0]["seed"] is None


def test_same_sweep_as_the_command(cli, rows, tmp_path):
    _, got = rows
    cli("study", FENCE, "--out", tmp_path, "--frames", "1", "--filters", "box,triangle", "--points", "grid",
        "--samples", "1,4", "--hardware", "accum", "--repeats", "1", "--no-plots", "--quiet")
    ref = read_csv(tmp_path / "results.csv")
    assert len(ref) == len(got)
    for g, r in zip(got, ref):
        assert {c: v for c, v in g.items() if c not in TIMES} == \
            {c: typed(c, v) for c, v in r.items() if c not in TIMES}


def test_rmse_against_renders(rows, device):
    # Each row's rmse is the fused render's distance to the exact integration (its reference),
    # with the study's one spatial sample: computed here from the two renders.
    _, got = rows
    scene = accumcl.Scene.load(str(FENCE))
    exact = accumcl.render(scene, 1, integrate="exact", spatial_samples=1, filter="box", device=device)
    for row in got:
        if row["filter"] != "box:width=1":
            continue
        img = accumcl.render(scene, 1, filter=row["filter"], samples=row["samples"], weighting=row["weighting"],
                             points=row["points"], fused=True, spatial_samples=1, device=device)
        rmse = float(np.sqrt(np.mean((img.astype(np.float64) - exact) ** 2)))
        assert row["rmse"] == pytest.approx(rmse, rel=1e-8)
        assert row["reference"] == "exact"


def test_to_pandas_or_its_absence(rows):
    _, got = rows
    try:
        import pandas  # noqa: F401
    except ImportError:
        with pytest.raises(ImportError):
            got.to_pandas()
    else:
        df = got.to_pandas()
        assert list(df.columns) == got.columns and len(df) == len(got)


def test_dict_scene_and_temporary_folder(device):
    import json

    d = json.loads(FENCE.read_text())
    got = accumcl.study(accumcl.Scene.from_dict(d, name="fence"), filters="box", weightings="weighted",
                        points="grid", samples=2, hardware="accum", repeats=1, frames=(1, 1), device=device)
    assert len(got) == 1 and got[0]["scene"] == "fence" and got[0]["samples"] == 2


def test_bad_options(cli, tmp_path):
    p = cli("study", FENCE, "--out", tmp_path, "--seeds", "0", check=False)
    with pytest.raises(accumcl.InputError) as e:
        accumcl.study(str(FENCE), tmp_path / "py", seeds=0)
    assert "accumcl: " + str(e.value) == p.stderr.strip().splitlines()[-1]
