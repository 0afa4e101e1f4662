#!/usr/bin/env bash
# The profile solver's error against run time in the README's "Performance" section:
# `granhydro work-precision` on the study's N60 G15 bed (Garzó–Dufty, ε = 0.87), every
# integration method at tolerances 1e-4 … 1e-12 against a Radau solve at 1e-13, writing the
# table to examples/output/work-precision/n60g15.txt (with the machine's load before and
# after) and the plot to examples/output/work-precision/n60g15.svg.
#
# The times are wall-clock medians, so a rerun gives other numbers: .ci/check-figures checks
# these files' structure (every method of this build in the table and the plot), not their
# bytes. BUDGET (default 1) sets the seconds of repeated solves per point. Runs from any
# directory; the binary is run through cargo, so a CARGO_TARGET_DIR is honoured.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
budget="${BUDGET:-1}"
cargo build --release -q --locked -p granhydro-cli
dir=examples/output/work-precision
mkdir -p "$dir"
{
    echo "load average before: $(cut -d' ' -f1-3 /proc/loadavg)"
    cargo run --release -q --locked -p granhydro-cli -- work-precision --example n60g15 \
        --budget "$budget" --plot "$dir/n60g15.svg"
    echo "load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
} >"$dir/n60g15.txt"
