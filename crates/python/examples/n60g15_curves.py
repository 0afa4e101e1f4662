"""The study's N60 G15 model curves (Huan et al., Phys. Rev. E 69, 041302 (2004), Fig. 10:
Garzó–Dufty at ε = 0.87, n_A* = 3.42, q0* = 3.4), with Lun and elastic Enskog on the same bed
for comparison (dashed: both are outside their range ε ≥ 0.9 here), drawn with matplotlib.

    python crates/python/examples/n60g15_curves.py [out.png]

Needs granhydro (pip install ./crates/python) and matplotlib.
"""

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import granhydro as gh  # noqa: E402

REPO = Path(__file__).resolve().parents[3]
out = Path(sys.argv[1]) if len(sys.argv) > 1 else Path("n60g15.png")

scene = gh.Scene(REPO / "examples" / "n60g15.toml")
z = np.linspace(0.0, 12.0, 241)
fig, (ax_n, ax_t) = plt.subplots(1, 2, figsize=(10, 4.2), sharex=True)
for name, colour in [("garzo-dufty", "C0"), ("lun", "C1"), ("elastic-enskog", "C2")]:
    closure = scene.closure if name == scene.closure.name else gh.Closure(
        name, restitution=scene.closure.restitution)
    p = gh.solve(scene, closure=closure)
    top = min(z[-1], p.summary["resolved_top_height"])
    at = p.at(z[z <= top])
    outside = bool(p.warnings)
    style = dict(color=colour, ls="--" if outside else "-", lw=1.8,
                 label=name + (" (outside its range)" if outside else ""))
    ax_n.plot(at["z"], at["n"], **style)
    ax_t.plot(at["z"], at["T"], **style)
    s = p.summary
    print(f"{name:>16}: n*(0) = {s['bottom_density']:.6f}, T*(0) = {s['bottom_temperature']:.6f}, "
          f"peak n* = {s['peak_density']:.6f} at z* = {s['peak_height']:.4f}, "
          f"T* min = {s['temperature_min']}")
ax_n.set(xlabel="height z* = z/d", ylabel="density n* = n d³")
ax_t.set(xlabel="height z* = z/d", ylabel="granular temperature T* = T/(m g d)")
for ax in (ax_n, ax_t):
    ax.grid(alpha=0.3)
ax_n.legend(loc="upper right", fontsize=9)
fig.suptitle("N60 G15: ε = 0.87, n_A* = 3.42, q0* = 3.4 (Garzó–Dufty and two other closures)")
fig.tight_layout()
fig.savefig(out, dpi=120)
print(f"wrote {out}")
