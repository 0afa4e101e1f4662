#!/usr/bin/env bash
# Regenerates the theory comparison in examples/report/ (REPORT.md, report.json, figures/ and
# fits/) from the cached simulation outputs in examples/report/data/: `granhydro report` picks
# the fitted heights, writes a study file per group of beds, fits every closure and draws the
# figures (about half a minute). With --simulate the simulations are run afresh first
# (examples/report/simulate.sh --force, about ten minutes).
#
# Runs from any directory; the binary is run through cargo, so a CARGO_TARGET_DIR (or a
# configured target directory) is honoured.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/../.."
if [ "${1:-}" = "--simulate" ]; then
  bash examples/report/simulate.sh --force
fi
cargo build --release -q -p granhydro-cli
cargo run --release -q -p granhydro-cli -- report examples/report/report.toml
