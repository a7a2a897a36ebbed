"""The package's face: docstrings help() shows, the .pyi stub against the package, devices and device=."""

import ast
import inspect
import pathlib

import numpy as np
import pytest

import accumcl
from conftest import EXAMPLES, ROOT

STUB = ROOT / "python" / "accumcl" / "__init__.pyi"


def public_callables():
    for name in accumcl.__all__:
        obj = getattr(accumcl, name)
        yield name, obj
        if inspect.isclass(obj) and not issubclass(obj, BaseException):
            for attr, member in vars(obj).items():
                if not attr.startswith("_") and callable(member) and not isinstance(member, property):
                    yield f"{name}.{attr}", member


@pytest.mark.parametrize("name,obj", list(public_callables()), ids=lambda x: x if isinstance(x, str) else "")
def test_every_public_name_has_a_docstring(name, obj):
    doc = inspect.getdoc(obj)
    assert doc and len(doc) > 20, name


def test_help_shows_the_options():
    text = accumcl.render.__doc__ + accumcl.Renderer.__doc__
    for word in ("filter=", "samples=", "integrate=", "hardware=", "device=", "bit for bit"):
        assert word in text


def stub_names():
    tree = ast.parse(STUB.read_text())
    names = {}
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            names[node.name] = node
    return names


def test_stub_lists_every_public_name():
    names = stub_names()
    assert set(accumcl.__all__) <= set(names)
    for n in names:
        assert hasattr(accumcl, n), f"the stub has {n}, the package not"


@pytest.mark.parametrize("name", ["render_frames", "study", "resample"])
def test_stub_signatures_match_python_functions(name):
    node = stub_names()[name]
    stub = [a.arg for a in node.args.args + node.args.kwonlyargs]
    real = list(inspect.signature(getattr(accumcl, name)).parameters)
    real = [p for p in real if p != "options"]
    assert set(real) <= set(stub), set(real) - set(stub)


def test_stub_render_options_are_renderers():
    renderer = [p for p in inspect.signature(accumcl.Renderer.__init__).parameters if p not in ("self", "scene")]
    node = stub_names()["render"]
    stub = [a.arg for a in node.args.kwonlyargs]
    assert set(renderer) <= set(stub), set(renderer) - set(stub)


def test_devices_and_device_arguments(device):
    ds = accumcl.devices()
    assert ds and sum(d["default"] for d in ds) == 1
    default = next(d for d in ds if d["default"])
    assert accumcl.Device().index == default["index"] == device.index
    assert accumcl.Device(default["index"]).name == default["name"]
    a = accumcl.AccumBuffer(2, 2, 1, device=default["index"])
    b = accumcl.AccumBuffer(2, 2, 1, device=device)
    assert a.device.index == b.device.index
    r = accumcl.Renderer(str(EXAMPLES / "star.json"), samples=1, spatial_samples=1, device=device)
    assert r.device.index == device.index
    assert "accumcl.Device(" in repr(device)


def test_scene_properties():
    s = accumcl.Scene.load(str(EXAMPLES / "picket_fence.json"))
    assert (s.width, s.height, s.channels, s.frames, s.is_3d) == (512, 64, 1, (0, 5), False)
    assert s.path.endswith("picket_fence.json") and s.name == "picket_fence" and s.object_count == 1
    assert accumcl.Scene.from_dict({"width": 4, "height": 2, "objects": []}).path is None


def test_image_round_trip(tmp_path):
    a = np.arange(24, dtype=np.float32).reshape(2, 4, 3) / 23 - 0.5  # negative values too
    accumcl.write_image(str(tmp_path / "a.exr"), a)
    np.testing.assert_array_equal(accumcl.read_image(str(tmp_path / "a.exr")), a)
    accumcl.write_image(str(tmp_path / "a.png"), a)
    q = accumcl.read_image(str(tmp_path / "a.png"))
    k = np.floor(np.clip(a.astype(np.float64), 0, 1) * 255 + 0.5)  # 8 bits, clamped, rounded to nearest
    np.testing.assert_allclose(q, k / 255, rtol=0, atol=1e-7)  # read back as k/255


def test_exception_hierarchy():
    assert issubclass(accumcl.InputError, ValueError)
    assert issubclass(accumcl.DeviceError, RuntimeError)
    assert issubclass(accumcl.Note, UserWarning)
    assert accumcl.InputError.__module__ == "accumcl"
