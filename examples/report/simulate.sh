#!/usr/bin/env bash
# Runs the report's simulations (examples/report/sim/*.toml) into examples/report/data/NAME/,
# skipping any whose summary.json exists unless --force is given; plus a second seed of the
# N60 Γ15 bed (data/n60g15-seed2), the check of the block-averaged error bars.
# Takes about ten minutes; the outputs are committed, so the report
# (examples/report/run.sh) regenerates from them without simulating.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/../.."
force=${1:-}
[ -n "${GRANHYDRO_BIN:-}" ] || cargo build --release -q -p granhydro-cli
# the binary just built (not `cargo run`, which would rebuild from an edited tree mid-way)
bin="${GRANHYDRO_BIN:-$(cargo metadata --format-version 1 --no-deps | sed -n 's/.*"target_directory":"\([^"]*\)".*/\1/p')/release/granhydro}"
granhydro() { "$bin" "$@"; }
run() { # NAME SPEC [ARGS...]
  local name=$1 spec=$2; shift 2
  local dir=examples/report/data/$name
  if [ -f "$dir/summary.json" ] && [ "$force" != "--force" ]; then return; fi
  rm -rf "$dir"
  echo "simulating $name" >&2
  granhydro simulate "$spec" --output "$dir" "$@" --format json >/dev/null
  trim "$dir"
}
# Keeps the committed cache small: the velocity distributions, the phase-resolved table and the
# NMR signal of slices starting below 12 d only (the report uses no higher ones), and no
# horizontal NMR signal.
trim() {
  local dir=$1 mm
  mm=$(awk -F' = ' '/^grain_diameter_mm/ {print 12 * $2}' "$spec")
  awk -F, 'NR == 1 || $1 + 0 < 12' "$dir/velocities.csv" > "$dir/velocities.tmp"
  mv "$dir/velocities.tmp" "$dir/velocities.csv"
  awk -F, 'NR == 1 || $1 + 0 < 12' "$dir/phases.csv" > "$dir/phases.tmp"
  mv "$dir/phases.tmp" "$dir/phases.csv"
  awk -F, -v top="$mm" 'NR == 1 || $1 + 0 < top' "$dir/nmr_z.csv" > "$dir/nmr_z.tmp"
  mv "$dir/nmr_z.tmp" "$dir/nmr_z.csv"
  rm -f "$dir/nmr_x.csv"
}
for spec in examples/report/sim/*.toml; do
  run "$(basename "$spec" .toml)" "$spec"
done
run n60g15-seed2 examples/report/sim/n60g15.toml --seed 2
