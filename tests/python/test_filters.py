"""Filters from Python: the C++ tests' closed forms (tests/test_filter.cpp), vectorisation, kinds."""

import math

import numpy as np
import pytest

import accumcl


def sinc(x):
    return np.sinc(x)  # sin(pi x) / (pi x)


def test_frequency_response_closed_forms():
    # The 180-degree shutter's reversed fence: H(3) = sin(3 pi/2) / (3 pi/2).
    assert accumcl.Filter("box:width=0.5").H(3.0) == pytest.approx(-2 / (3 * math.pi), abs=1e-14)
    f = np.array([0.05, 0.3, 0.9, 1.7, 2.5, 4.0, 11.0])
    np.testing.assert_allclose(accumcl.Filter("box:width=0.8").H(f), sinc(0.8 * f), rtol=0, atol=1e-14)
    np.testing.assert_allclose(accumcl.Filter("triangle:radius=1.5").H(f), sinc(1.5 * f) ** 2, rtol=0, atol=1e-14)
    np.testing.assert_allclose(accumcl.Filter("bspline:radius=3").H(f), sinc(1.5 * f) ** 4, rtol=0, atol=1e-13)
    np.testing.assert_allclose(accumcl.Filter("gaussian:sigma=0.3,radius=4.5").H(f),
                               np.exp(-2 * math.pi ** 2 * 0.09 * f * f), rtol=0, atol=1e-13)


def test_closed_form_cdfs():
    t = np.array([-0.9, -0.3, 0.0, 0.4, 0.95])
    box, tri = accumcl.Filter("box:width=2"), accumcl.Filter("triangle:radius=2")
    np.testing.assert_allclose(box.abs_cdf(t), (t + 1) / 2, rtol=0, atol=1e-15)
    np.testing.assert_allclose(box.cdf(t), (t + 1) / 2, rtol=0, atol=1e-15)
    expected = np.where(t <= 0, (t + 2) ** 2 / 8, 1 - (2 - t) ** 2 / 8)
    np.testing.assert_allclose(tri.cdf(t), expected, rtol=0, atol=1e-15)
    g = accumcl.Filter("gaussian:sigma=0.4,radius=1")
    s2 = 0.4 * math.sqrt(2)
    for x in [-0.99, -0.5, 0.0, 0.3, 0.999]:
        assert g.cdf(x) == pytest.approx((math.erf(x / s2) + math.erf(1 / s2)) / (2 * math.erf(1 / s2)), abs=1e-14)


def test_h_against_definitions():
    # box: 1/width on |t| <= width/2; triangle: (1 - |t|/R)/R; gaussian: exp(-t^2/2s^2) renormalised on [-R, R].
    t = np.linspace(-2, 2, 41)
    np.testing.assert_array_equal(accumcl.Filter("box:width=0.5").h(t), np.where(np.abs(t) <= 0.25, 2.0, 0.0))
    np.testing.assert_allclose(accumcl.Filter("triangle:radius=1.5").h(t),
                               np.clip(1 - np.abs(t) / 1.5, 0, None) / 1.5, rtol=0, atol=1e-15)
    s, r = 0.5, 1.5
    norm = s * math.sqrt(2 * math.pi) * math.erf(r / (s * math.sqrt(2)))
    np.testing.assert_allclose(accumcl.Filter("gaussian").h(t),
                               np.where(np.abs(t) <= r, np.exp(-t * t / (2 * s * s)) / norm, 0), rtol=1e-12, atol=1e-15)


def test_integral_is_cdf_difference_and_quadrature():
    f = accumcl.Filter("catmull-rom")
    a = np.array([-2.0, -1.0, 0.3])
    b = np.array([[2.0], [0.5]])
    got = f.integral(a, b)
    assert got.shape == (2, 3)  # broadcast as numpy does
    np.testing.assert_allclose(got, f.cdf(b) - f.cdf(a), rtol=0, atol=1e-15)
    # Against a trapezoid rule of h itself (independent of the CDF's closed form).
    x = np.linspace(-1.0, 0.5, 200001)
    y = f.h(x)
    trap = float(np.sum((y[1:] + y[:-1]) * np.diff(x)) / 2)
    assert f.integral(-1.0, 0.5) == pytest.approx(trap, abs=1e-9)
    assert f.integral(-2, 2) == pytest.approx(1.0, abs=1e-12)
    assert f.abs_integral > 1  # negative lobes


def test_vectorised_shapes_and_scalars():
    f = accumcl.Filter("mitchell")
    assert isinstance(f.h(0.1), float)
    assert f.h(np.zeros((3, 4))).shape == (3, 4)
    assert f.H([0.0, 0.5]).dtype == np.float64
    assert f.h([0.1, -0.1]).tolist() == [f.h(0.1), f.h(-0.1)]
    tr = accumcl.Filter("trapezoid:open=0.1,close=0.2,width=0.5").transform([0.0, 1.0])
    assert tr.dtype == np.complex128 and tr[0] == pytest.approx(1.0)


def test_properties_and_specs():
    f = accumcl.Filter("gaussian")
    assert f.spec == "gaussian:sigma=0.5,radius=1.5"
    assert f.radius == 1.5 and f.support == (-1.5, 1.5) and f.name == "gaussian" and f.is_even
    assert accumcl.Filter("bartlett").spec == "triangle:radius=1"
    assert accumcl.Filter(f.spec).spec == f.spec
    assert repr(f) == "accumcl.Filter('gaussian:sigma=0.5,radius=1.5')"
    comb = accumcl.Filter("comb")
    assert comb.is_comb and comb.radius == 0 and comb.H(3.0) == 1.0


def test_degenerate_filter_is_the_comb_with_a_note():
    with pytest.warns(accumcl.Note, match="comb"):
        f = accumcl.Filter("box:width=0")
    assert f.is_comb


def test_filter_kinds_match_the_commands_list(cli):
    kinds = accumcl.filter_kinds()
    names = [k["name"] for k in kinds]
    assert names[:3] == ["comb", "box", "triangle"]
    assert {"gaussian", "mitchell", "lanczos", "curve", "trapezoid"} <= set(names)
    gauss = next(k for k in kinds if k["name"] == "gaussian")
    assert gauss["keys"] == {"sigma": 0.5, "radius": 1.5}
    listing = cli("filters").stdout
    for n in names:
        assert n in listing


@pytest.mark.parametrize("spec,token", [("gaussian:sigma=-1", "sigma=-1"), ("box:widht=2", "widht"), ("nosuch", "nosuch")])
def test_bad_specs_name_the_token(spec, token):
    with pytest.raises(accumcl.InputError, match=token):
        accumcl.Filter(spec)
