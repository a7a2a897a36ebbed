"""The paper's picket fence: the contrast of a moving fence against the filter's H(f).

A fence of period P moving at v px/frame flickers at f = v/P cycles per frame; a temporal
filter scales its fundamental by H(f). The box shutter's sinc goes negative (the fence
appears where the gaps are), the Gaussian's does not. Usage:
    python fence_contrast.py [OUT.png] [--speeds N]
"""
import sys

import matplotlib.pyplot as plt
import numpy as np

import accumcl

out = next((a for a in sys.argv[1:] if a.endswith(".png")), "fence_contrast.png")
n = int(sys.argv[sys.argv.index("--speeds") + 1]) if "--speeds" in sys.argv else 24
P, W = 16, 128
speeds = np.linspace(0, 2.5 * P, n)  # up to f = 2.5 cycles per frame


def fundamental(img):  # the coefficient of the fence's period along the middle row
    row = img[img.shape[0] // 2, :, 0].astype(np.float64)
    return np.sum(row * np.exp(-2j * np.pi * (np.arange(W) + 0.5) / P))


def fence(v):
    return accumcl.Scene.from_dict({"width": W, "height": 8, "frames": [0, 0], "objects": [
        {"type": "fence", "period": P, "duty": 0.5, "motion": {"velocity": [v, 0]}}]})


still = fundamental(accumcl.render(fence(0), integrate="exact"))
f = np.linspace(0, 2.5, 500)
for spec in ["box:width=1", "gaussian:sigma=0.5"]:
    c = [np.real(fundamental(accumcl.render(fence(v), filter=spec, integrate="exact")) / still) for v in speeds]
    line, = plt.plot(f, accumcl.Filter(spec).H(f), label=f"H(f), {spec}")
    plt.plot(speeds / P, c, "o", color=line.get_color(), label=f"rendered contrast, {spec}")
plt.axhline(0, color="grey", lw=0.5)
plt.xlabel("f = v / period (cycles per frame)")
plt.ylabel("fundamental contrast")
plt.legend()
plt.savefig(out, dpi=120)
print("wrote", out)
