"""Long calls release the GIL, and Ctrl-C (SIGINT) stops them with KeyboardInterrupt: between the frames
of render_frames, and between the 4096-pass chunks of one long frame."""

import csv
import os
import signal
import subprocess
import sys
import textwrap
import threading
import time

import pytest

import accumcl
from conftest import BUILD, EXAMPLES

TINY = {"width": 16, "height": 16, "frames": [0, 100000],
        "objects": [{"type": "fence", "period": 4, "duty": 0.5, "motion": {"velocity": [1, 0]}}]}


def start(code):
    env = dict(os.environ, PYTHONPATH=str(BUILD / "python"))
    return subprocess.Popen([sys.executable, "-c", textwrap.dedent(code)], env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)


def interrupt_when(p, marker, wait=0.5):
    """Waits for a line starting with `marker` on p's stdout, then `wait` seconds, sends SIGINT;
    returns (stdout words, stderr, seconds from SIGINT to exit)."""
    lines = []
    for line in p.stdout:
        lines += line.split()
        if line.startswith(marker):
            time.sleep(wait)
            p.send_signal(signal.SIGINT)
            break
    t0 = time.monotonic()
    out, err = p.communicate(timeout=60)
    lines += out.split()
    return lines, err, time.monotonic() - t0


def test_ctrl_c_between_frames():
    p = start(f"""
        import accumcl, sys
        n = 0
        try:
            for k, img in accumcl.render_frames(accumcl.Scene.from_dict({TINY!r}), samples=64, spatial_samples=4):
                n += 1
                if n == 3:
                    print("rendering", flush=True)
        except KeyboardInterrupt:
            print("KeyboardInterrupt", n)
            sys.exit(3)
        print("finished")
        """)
    lines, err, seconds = interrupt_when(p, "rendering")
    assert p.returncode == 3, err
    assert "KeyboardInterrupt" in lines and "finished" not in lines
    assert seconds < 10


def test_ctrl_c_within_a_long_frame():
    # 300000 passes: 74 chunks of 4096. The progress callback is a C builtin (dict.__setitem__),
    # which runs no bytecode and so no Python signal handler: only the module's own check between
    # chunks can stop the frame. A watcher thread (it runs while the render has released the GIL)
    # says when the third chunk has begun; the interrupt sent then must stop the frame within a
    # few chunks, and the frame never completes (no final progress(total, total)).
    p = start(f"""
        import accumcl, sys, threading, time
        seen = {{}}
        scene = accumcl.Scene.from_dict({TINY!r})
        accumcl.render(scene, samples=8, spatial_samples=1)  # kernels built before
        def watch():
            while len(seen) < 3:
                time.sleep(0.001)
            print("passes", max(seen), flush=True)
        threading.Thread(target=watch, daemon=True).start()
        try:
            accumcl.render(scene, samples=300000, spatial_samples=1, progress=seen.__setitem__)
        except KeyboardInterrupt:
            print("KeyboardInterrupt", max(seen), 300000 in seen)
            sys.exit(3)
        print("finished")
        """)
    lines, err, seconds = interrupt_when(p, "passes", wait=0)
    assert p.returncode == 3, err
    marker = int(lines[lines.index("passes") + 1])
    i = lines.index("KeyboardInterrupt")
    # Stopped inside the frame, a few chunks after the interrupt (one check after the frame
    # would have seen every chunk: 299008).
    assert marker <= int(lines[i + 1]) <= marker + 8 * 4096 and lines[i + 2] == "False", lines
    assert seconds < 10


def test_the_gil_is_released_during_a_render(device):
    scene = accumcl.Scene.from_dict(TINY)
    accumcl.render(scene, samples=8, spatial_samples=1, device=device)  # kernels built, outside the count
    ticks, stop = [], threading.Event()

    def spin():
        n = 0
        while not stop.is_set():
            n += 1
            if n % 1000 == 0:
                ticks.append(time.monotonic())

    t = threading.Thread(target=spin)
    t.start()
    try:
        time.sleep(0.05)
        t0 = time.monotonic()
        accumcl.render(scene, samples=40000, spatial_samples=1, device=device)
        t1 = time.monotonic()
    finally:
        stop.set()
        t.join()
    # The thread's progress while the render ran, leaving out its first and last 50 ms (Python
    # switches threads every 5 ms when the GIL is asked for): holding the GIL, the render would
    # leave the thread no bytecode at all inside one C++ call; released, it counts throughout.
    assert t1 - t0 > 0.3
    inside = [x for x in ticks if t0 + 0.05 < x < t1 - 0.05]
    assert len(inside) > 20, (len(inside), t1 - t0)


def test_ctrl_c_between_the_runs_of_a_study(tmp_path):
    # As above, with a C builtin for progress (called after each run) and a watcher thread: the
    # interrupt stops the sweep, and results.csv holds whole lines only (each with its check).
    out = tmp_path / "study"
    p = start(f"""
        import accumcl, sys, threading, time
        seen = {{}}
        def watch():
            while len(seen) < 3:
                time.sleep(0.001)
            print("runs", len(seen), flush=True)
        threading.Thread(target=watch, daemon=True).start()
        try:
            accumcl.study({str(EXAMPLES / "picket_fence.json")!r}, {str(out)!r}, frames=1,
                          filters="box,gaussian,triangle,mitchell", points="grid,jitter,random,sobol",
                          samples="1,2,4,8,16,32,64", hardware="accum", seeds=1, repeats=1,
                          progress=seen.__setitem__)
        except KeyboardInterrupt:
            print("KeyboardInterrupt", len(seen))
            sys.exit(3)
        print("finished")
        """)
    lines, err, seconds = interrupt_when(p, "runs", wait=0)
    assert p.returncode == 3, err
    runs = int(lines[lines.index("KeyboardInterrupt") + 1])
    assert runs < 4 * 2 * 4 * 7  # 224 runs in the sweep
    assert seconds < 10
    with open(out / "results.csv") as f:
        rows = list(csv.reader(f))
    assert rows[0][-1] == "check" and len(rows) >= 2
    assert all(len(r) == len(rows[0]) and len(r[-1]) == 16 for r in rows[1:])
