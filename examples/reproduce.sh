#!/usr/bin/env bash
# Regenerates the model curves of the study's Figs. 10, 9, 11 and
# 12 of Huan et al. 2004 (Garzó–Dufty, ε = 0.87) as CSV and SVG in examples/output/, the closure
# comparison on the N60 G15 bed, the joint fits of examples/study, the phase maps of the example
# sweeps, the theory comparison against the simulation (examples/report/) and the picture of the
# simulated bed (examples/output/trajectory-n60g15.svg).
#
# Runs from any directory; the binary is run through cargo, so a CARGO_TARGET_DIR (or a
# configured target directory) is honoured.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
cargo build --release -q -p granhydro-cli
granhydro() { cargo run --release -q -p granhydro-cli -- "$@"; }
mkdir -p examples/output
for bed in n45g15 n60g15 n80g15 n60g18; do
  granhydro solve "examples/$bed.toml" --points 241 --z-max 12 \
    --output "examples/output/$bed.csv" --plot "examples/output/$bed.svg"
done
# Lun and elastic Enskog at ε = 0.87 are outside their range ε ≥ 0.9: dashed and marked (!).
granhydro compare examples/n60g15.toml --closures garzo-dufty,lun,elastic-enskog \
  --z-max 12 --plot examples/output/n60g15-compare.svg
# The joint fit of examples/study (synthetic data from Garzó–Dufty at ε = 0.87), three theories,
# and all five (the dilute theories fit these dense beds badly and are flagged).
granhydro fit examples/study/study.toml --closures garzo-dufty,lun,elastic-enskog \
  --plot examples/output/study-fit.svg
granhydro fit examples/study/study.toml \
  --closures garzo-dufty,lun,sela-goldhirsch,elastic-enskog,brey-dufty-kim-santos \
  --plot examples/output/study-fit-all-closures.svg
# Phase maps of the two example sweeps (examples/sweeps/); the rows go to examples/output/*.csv
# (not committed: 1.6 MB and 0.5 MB), the maps are committed.
granhydro sweep examples/sweeps/n60-layers-heat.toml --output examples/output/sweep-n60-layers-heat.csv \
  --plot examples/output/sweep-n60-layers-heat.svg --contour bottom_to_peak
granhydro sweep examples/sweeps/restitution-heat.toml --output examples/output/sweep-restitution-heat.csv \
  --plot examples/output/sweep-restitution-heat.svg --contour knudsen_floor
# The theory comparison against the event-driven simulation (examples/report/REPORT.md, its
# figures, study files and report.json), regenerated from the simulation outputs cached in
# examples/report/data/; rerunning the simulations themselves is examples/report/simulate.sh.
granhydro report examples/report/report.toml
# The README's picture of the bed: the last cycle of a short run of the study's N60 Γ15 bed as
# extended XYZ snapshots every 4 ms (simulate --trajectory), drawn by examples/trajectory/render.py.
traj=$(mktemp -d)
trap 'rm -rf "$traj"' EXIT
granhydro simulate examples/trajectory/n60g15.toml --trajectory "$traj/n60g15.xyz" --every 0.004 \
  --format json >/dev/null
python3 examples/trajectory/render.py "$traj/n60g15.xyz" examples/output/trajectory-n60g15.svg --last 6
