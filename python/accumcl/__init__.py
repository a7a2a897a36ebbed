"""accumcl: accumulation-buffer and T-buffer motion blur on OpenCL, from Python.

The library behind the ``accumcl`` command, with numpy arrays in and out
(docs/python.md). Images are float32 arrays of shape (height, width,
channels): row 0 is the top row, channels last, linear values (no transfer
curve). Time is in frames, space in pixels.

    >>> import accumcl
    >>> f = accumcl.Filter("gaussian:sigma=0.5")
    >>> frame = accumcl.render(accumcl.Scene.load("examples/star.json"), filter=f, samples=16)

Every function takes the options of the command of the same name, as keyword
arguments with the command's defaults and its one-line messages on bad input
(InputError, a ValueError). Long calls release the GIL and stop on Ctrl-C
with KeyboardInterrupt; render, render_frames, study and resample take a
progress= callback (a function of (done, total), or a tqdm bar).
"""

from __future__ import annotations

import csv as _csv
import json as _json
import os as _os
import tempfile as _tempfile

from ._accumcl import (  # noqa: F401  (the public names of the core)
    AccumBuffer,
    Device,
    DeviceError,
    Filter,
    InputError,
    Note,
    Scene,
    TBuffer,
    devices,
    filter_kinds,
    read_image,
    schedule,
    write_image,
)
from . import _accumcl as _core

__all__ = [
    "AccumBuffer", "Device", "DeviceError", "Filter", "InputError", "Note", "Renderer", "Scene",
    "StudyRows", "TBuffer", "devices", "filter_kinds", "read_image", "render", "render_frames",
    "resample", "schedule", "study", "write_image",
]

__version__ = "0.1.0"


def _progress_function(progress):
    """progress= as a function of (done, total): a callable, or a tqdm-like bar (update/refresh)."""
    if progress is None:
        return None
    if hasattr(progress, "refresh") and hasattr(progress, "n"):
        bar = progress

        def update(done, total):
            bar.total = total
            bar.n = done
            bar.refresh()

        return update
    if not callable(progress):
        raise TypeError("progress: expected a function of (done, total) or a tqdm bar")
    return progress


class Renderer:
    """A scene with its render options, ready to render frames (`accumcl render` without the files).

    Renderer(scene, *, filter="box", samples=16, weighting="weighted", points="grid", seed=0,
             normalize="sum", scramble="owen", joint=False, spatial="gaussian:sigma=1",
             spatial_samples=16, shutter_offset=0.0, integrate="passes", fused=False,
             hardware="accum", color="fp32", accum="fp32", overflow="wrap", channels=None,
             full=False, rolling_shutter=0.0, max_samples=4096, device=None)

    Each keyword is the command's option of the same name (underscores for dashes), with its
    default. None (the default of most) is "not given": the command's default shown above,
    which can depend on other options as the command's does: samples="auto[:TOL]" takes sobol
    points, importance weighting and an fp64 buffer unless they are given, spatial_samples is 1
    with joint=True, integrate="exact" notes the options it ignores only when given, and
    integrate="passes" given with samples="auto[:TOL]" keeps every tile on passes (not given,
    tiles choose between exact integration and passes).
    filter and spatial take a spec or a Filter; samples an int or "auto[:TOL]"; hardware
    "accum" or "tbuffer:M"; integrate "passes" or "exact" (the N = infinity limit). The
    kernels are built (once per device and options) when it is made.
    """

    def __init__(self, scene, *, filter="box", samples=None, weighting=None, points=None, seed=None,
                 normalize=None, scramble=None, joint=False, spatial=None, spatial_samples=None,
                 shutter_offset=None, integrate=None, fused=False, hardware="accum", color=None,
                 accum=None, overflow=None, channels=None, full=False, rolling_shutter=None,
                 max_samples=None, device=None):
        options = dict(filter=filter, samples=samples, weighting=weighting, points=points, seed=seed,
                       normalize=normalize, scramble=scramble, joint=joint, spatial=spatial,
                       spatial_samples=spatial_samples, shutter_offset=shutter_offset,
                       integrate=integrate, fused=fused, hardware=hardware, color=color, accum=accum,
                       overflow=overflow, channels=channels, full=full,
                       rolling_shutter=rolling_shutter, max_samples=max_samples)
        self.scene = _scene_of(scene)
        self._r = _core._Renderer(self.scene, options, device)

    def render(self, frame=0, *, progress=None):
        """Renders output frame `frame`: float32 (height, width, channels), the pixels
        `accumcl render` writes to an EXR with the same options, bit for bit.

        progress(done, total) is called in passes (before, after, and every 4096 passes of a
        longer frame); Ctrl-C stops the frame there with KeyboardInterrupt."""
        return self._r.render(frame, _progress_function(progress))

    def schedule(self, frame=0):
        """The passes frame `frame` is drawn with (a structured array as accumcl.schedule
        gives), or None for integrate="exact", which draws none."""
        return self._r.schedule(frame)

    @property
    def width(self):
        return self._r.width

    @property
    def height(self):
        return self._r.height

    @property
    def channels(self):
        """The channels of its frames (the scene's: 1 grey, 3 colour; or channels=)."""
        return self._r.channels

    @property
    def notes(self):
        """The notes the command would print about these options (also given as accumcl.Note warnings)."""
        return list(self._r.notes)

    @property
    def device(self):
        return self._r.device

    def __repr__(self):
        return f"<accumcl.Renderer {self.scene.name}: {self.width}x{self.height}x{self.channels}, {self._r.kind}>"


def _scene_of(scene):
    if isinstance(scene, Scene):
        return scene
    if isinstance(scene, (str, _os.PathLike)):
        return Scene.load(_os.fspath(scene))
    if isinstance(scene, dict):
        return Scene.from_dict(scene)
    raise TypeError("scene: expected an accumcl.Scene, a path or a dict")


def render(scene, frame=0, *, progress=None, **options):
    """render(scene, frame=0, *, filter="box", samples=16, integrate="passes", fused=False,
              hardware="accum", ..., device=None, progress=None) -> numpy.ndarray

    Renders one frame of `scene` (a Scene, a path or a dict) as `accumcl render SCENE --frames
    FRAME --out F.exr` with the same options writes it: float32 (height, width, channels),
    row 0 the top row, linear, bit for bit the EXR's pixels. The options are Renderer's.

    >>> img = accumcl.render(accumcl.Scene.load("examples/star.json"), filter="gaussian", samples=32)
    """
    return Renderer(scene, **options).render(frame, progress=progress)


def render_frames(scene, frames=None, *, progress=None, **options):
    """render_frames(scene, frames=None, *, progress=None, **options) -> iterator of (frame, ndarray)

    Renders the frames one at a time, as a generator of (frame number, image): frames is None
    (the scene's), an int, "A-B", or a (first, last) pair, inclusive. The options are
    Renderer's; the kernels are built once for them all. progress(done, total) counts frames.
    Stopping the loop (break, Ctrl-C) leaves the rest unrendered."""
    r = Renderer(scene, **options)
    if isinstance(frames, tuple) or isinstance(frames, list):
        first, last = frames
        frames = f"{int(first)}-{int(last)}" if first != last else f"{int(first)}"
    elif isinstance(frames, range):
        if frames.step != 1 or len(frames) == 0:
            raise InputError("--frames: a range of step 1 with at least one frame")
        frames = f"{frames.start}-{frames.stop - 1}"
    first, last = _core._frame_range(frames, r.scene)
    report = _progress_function(progress)
    total = last - first + 1
    for i in range(total):
        if report:
            report(i, total)
        k = first + i
        yield k, r.render(k)
    if report:
        report(total, total)


class StudyRows(list):
    """The rows of a study's results.csv, as dicts with its columns (in `columns`), in sweep order."""

    columns: list

    def to_pandas(self):
        """The rows as a pandas.DataFrame with the CSV's columns (pandas must be installed)."""
        import pandas

        return pandas.DataFrame(list(self), columns=self.columns)


_INTEGER_COLUMNS = {"frame", "samples", "seed", "spatial_samples"}
# Text whatever it looks like (a reference key or check of 16 decimal digits stays text).
_TEXT_COLUMNS = {"scene", "filter", "weighting", "points", "hardware", "accum", "reference", "path",
                 "reference_key", "check"}


def _typed(column, text):
    if text == "":
        return None
    if column in _TEXT_COLUMNS:
        return text
    if column in _INTEGER_COLUMNS:
        return int(text)
    try:
        return float(text)
    except ValueError:
        return text


def _list_word(value):
    if value is None or isinstance(value, str):
        return value
    if isinstance(value, Filter):
        return value.spec
    try:
        items = list(value)
    except TypeError:
        return value
    return ",".join(v.spec if isinstance(v, Filter) else str(v) for v in items)


def _absolute_paths(d, base):
    """A scene dict with the objects' relative "path"s made absolute against base."""
    d = _json.loads(_json.dumps(d))
    for o in d.get("objects", []) if isinstance(d, dict) else []:
        if isinstance(o, dict) and isinstance(o.get("path"), str) and not _os.path.isabs(o["path"]):
            o["path"] = _os.path.join(_os.path.abspath(base), o["path"])
    return d


def study(scene, out=None, *, frames=None, filters=None, weightings=None, points=None, samples=None,
          hardware=None, accum=None, seeds=None, repeats=None, spatial=None, spatial_samples=None,
          shutter_offset=None, path=None, device=None, progress=None):
    """The speed-accuracy study of `accumcl study` (docs/study.md): the rows of results.csv.

    study(scene, out=None, *, frames=None,
          filters="box:width=0.5,box,triangle,gaussian,mitchell,catmull-rom",
          weightings="weighted,importance", points="grid,jitter,random,sobol",
          samples="1,2,4,8,16,32,64,128,256", hardware="accum,tbuffer:2,tbuffer:4,tbuffer:8",
          accum="fp32", seeds=3, repeats=3, spatial="gaussian:sigma=1", spatial_samples=1,
          shutter_offset=0.0, path="fused", device=None, progress=None) -> StudyRows

    scene: a path, or a Scene (one made from a dict or text is written to OUT/NAME.json
    first, its images' relative paths made absolute). The lists take a comma-separated
    string as the command does, or a Python list. out: the folder of results.csv,
    summary.csv and the cached references (an existing one resumes); None works in a
    temporary folder removed afterwards. Returns a list of dicts, one per run, with the
    columns of results.csv (numbers as int or float, empty fields as None), and
    .to_pandas(). No plots are drawn. progress(done, total) counts passes."""
    options = dict(frames=frames, filters=_list_word(filters), weightings=_list_word(weightings),
                   points=_list_word(points), samples=_list_word(samples),
                   hardware=_list_word(hardware), accum=_list_word(accum), seeds=seeds,
                   repeats=repeats, spatial=spatial, spatial_samples=spatial_samples,
                   shutter_offset=shutter_offset, path=path)
    if isinstance(options["frames"], (tuple, list)):
        options["frames"] = "{}-{}".format(*options["frames"])
    report = _progress_function(progress)
    temporary = _tempfile.TemporaryDirectory(prefix="accumcl-study-") if out is None else None
    try:
        folder = temporary.name if temporary else _os.fspath(out)
        if isinstance(scene, (str, _os.PathLike)):
            scene_path = _os.fspath(scene)
        elif isinstance(scene, Scene) and scene.path is not None:
            scene_path = scene.path
        elif isinstance(scene, dict) or hasattr(scene, "_dict"):
            d = scene if isinstance(scene, dict) else scene._dict
            base = "." if isinstance(scene, dict) else scene._base_dir
            name = "scene" if isinstance(scene, dict) else scene.name
            _os.makedirs(folder, exist_ok=True)
            scene_path = _os.path.join(folder, name + ".json")
            with open(scene_path, "w") as f:
                _json.dump(_absolute_paths(d, base), f)
        elif isinstance(scene, Scene):
            raise InputError("study: a Scene made from JSON text has no file to study: give its path or a dict")
        else:
            raise TypeError("scene: expected a path, an accumcl.Scene or a dict")
        result = _core._study(scene_path, folder, options, device, report)
    finally:
        if temporary:
            temporary.cleanup()
    rows = StudyRows()
    rows.columns = list(result["columns"])
    for fields in _csv.reader(result["lines"]):
        rows.append({c: _typed(c, v) for c, v in zip(rows.columns, fields)})
    return rows


def resample(input, in_rate, out_rate, filter, out=None, *, edges=None, normalize=None, accum=None,
             in_frames=None, out_frames=None, shutter_offset=None, threads=None, allow_missing=False,
             png_compression=None, exr_compression=None, device=None, progress=None):
    """Resamples a frame sequence on disk to another rate, as `accumcl resample` (docs/resample.md).

    resample(input, in_rate, out_rate, filter, out=None, *, edges="renormalize", normalize="sum",
             accum="fp32", in_frames=None, out_frames=None, shutter_offset=0.0, threads=None,
             allow_missing=False, png_compression=2, exr_compression="piz", device=None,
             progress=None)

    input: the input pattern ("render/f.####.exr"); in_rate, out_rate: rates (240, "23.976",
    "24000/1001"); filter: a spec or Filter, its time in output frames. With out (a pattern)
    the output frames are written there and their numbers returned; without, a list of
    (frame, float32 array (height, width, channels)). progress(done, total) counts outputs."""
    options = dict(in_rate=in_rate, out_rate=out_rate, filter=filter, edges=edges, normalize=normalize,
                   accum=accum, in_frames=in_frames, out_frames=out_frames,
                   shutter_offset=shutter_offset, threads=threads, allow_missing=allow_missing,
                   png_compression=png_compression, exr_compression=exr_compression)
    for key in ("in_frames", "out_frames"):
        if isinstance(options[key], (tuple, list)):
            options[key] = "{}-{}".format(*options[key])
    return _core._resample(_os.fspath(input), None if out is None else _os.fspath(out), options, device,
                           _progress_function(progress))


_core_from_dict = Scene.from_dict


def _from_dict(d, base_dir=".", name="scene"):
    s = _core_from_dict(d, base_dir, name)
    s._dict = _json.loads(_json.dumps(d))
    s._base_dir = base_dir
    return s


_from_dict.__doc__ = _core_from_dict.__doc__
Scene.from_dict = staticmethod(_from_dict)

for _c in (AccumBuffer, Device, DeviceError, Filter, InputError, Note, Scene, TBuffer):
    _c.__module__ = "accumcl"
del _c
