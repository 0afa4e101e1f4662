"""Fits the example study (examples/study/study.toml: four beds, synthetic data of
Garzó–Dufty at ε = 0.87) with Garzó–Dufty and elastic Enskog, prints the parameters with
their standard errors and draws each data set with both fitted models (matplotlib).

    python crates/python/examples/fit_study.py [out.png]

Needs granhydro (pip install ./crates/python) and matplotlib.
"""

import csv
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import granhydro as gh  # noqa: E402

REPO = Path(__file__).resolve().parents[3]
STUDY = REPO / "examples" / "study" / "study.toml"
out = Path(sys.argv[1]) if len(sys.argv) > 1 else Path("study-fit.png")

fits = gh.fit(STUDY, closures=["garzo-dufty", "elastic-enskog"])
for f in fits:
    print(f"{f.closure}: χ² = {f.chi2:.2f} for {f.dof} dof (p = {f.p_value:.3g}), "
          f"AIC {f.aic:.2f}, {'converged' if f.converged else 'NOT converged'}")
    for name in f.names:
        se = f.stderr[name]
        print(f"    {name:<22} {f.parameters[name]:10.5f} ± {se:.5f}" if se is not None
              else f"    {name:<22} {f.parameters[name]:10.5f} (undetermined)")
    for w in f.warnings:
        print(f"    warning: {w}")

# the data files the study names, in its order (tomllib: Python 3.11)
import tomllib  # noqa: E402

with open(STUDY, "rb") as fh:
    files = {d["name"]: d["file"] for d in tomllib.load(fh)["dataset"]}
names = [d["name"] for d in fits[0].datasets]
fig, axes = plt.subplots(2, len(names), figsize=(4 * len(names), 6.5), sharex="col")
for j, name in enumerate(names):
    with open(STUDY.parent / files[name]) as fh:
        rows = list(csv.DictReader(line for line in fh if not line.startswith("#")))
    col = lambda key: np.array([float(r[key]) for r in rows])  # noqa: E731
    z, n, T = col("z"), col("n"), col("T")
    n_err, T_err = col("n_err"), col("T_err")
    axes[0, j].errorbar(z, n, n_err, fmt="o", ms=3, color="k", label="data")
    axes[1, j].errorbar(z, T, T_err, fmt="o", ms=3, color="k")
    for f, colour in zip(fits, ["C0", "C3"]):
        d, profile = f.datasets[j], f.profiles[j]
        zz = np.linspace(max(z.min(), d["floor"]), z.max(), 300)
        at = profile.at(np.clip(zz - d["floor"], 0, profile.summary["resolved_top_height"]))
        dashed = "--" if f.warnings else "-"
        label = f.closure + (" (flagged: see its warnings)" if f.warnings else "")
        axes[0, j].plot(zz, d["density_scale"] * at["n"], dashed, color=colour, label=label)
        axes[1, j].plot(zz, at["T"], dashed, color=colour)
    axes[0, j].set_title(name)
    axes[1, j].set_xlabel("height z (data origin), d")
axes[0, 0].set_ylabel("density n* = n d³")
axes[1, 0].set_ylabel("temperature T* = T/(m g d)")
axes[0, 0].legend(fontsize=8)
fig.suptitle("Joint fit of the example study: one ε, per bed q0* and floor z0")
fig.tight_layout()
fig.savefig(out, dpi=110)
print(f"wrote {out}")
