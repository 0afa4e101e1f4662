#!/usr/bin/env bash
# Regenerates the model curves of the study's Figs. 10, 9, 11 and
# 12 of Huan et al. 2004 (Garzó–Dufty, ε = 0.87) as CSV and SVG in examples/output/, and the closure
# comparison on the N60 G15 bed.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release -q -p granhydro-cli
bin=target/release/granhydro
mkdir -p examples/output
for bed in n45g15 n60g15 n80g15 n60g18; do
  "$bin" solve "examples/$bed.toml" --points 241 --z-max 12 \
    --output "examples/output/$bed.csv" --plot "examples/output/$bed.svg"
done
"$bin" compare examples/n60g15.toml --closures garzo-dufty,lun,elastic-enskog \
  --z-max 12 --plot examples/output/n60g15-compare.svg
# The joint fit of examples/study (synthetic data from Garzó–Dufty at ε = 0.87), three theories.
"$bin" fit examples/study/study.toml --closures garzo-dufty,lun,elastic-enskog \
  --plot examples/output/study-fit.svg
