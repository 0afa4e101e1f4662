#!/usr/bin/env bash
# Runs the report's simulations (examples/report/sim/*.toml) into examples/report/data/NAME/,
# skipping any whose summary.json exists unless --force is given; plus a second seed of the
# N60 Γ15 bed (data/n60g15-seed2), the check of the block-averaged error bars.
# Takes about ten minutes of CPU (five on two cores); the outputs are committed, so the report
# (examples/report/run.sh) regenerates from them without simulating.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/../.."
force=${1:-}
[ -n "${GRANHYDRO_BIN:-}" ] || cargo build --release -q -p granhydro-cli
# the binary just built (not `cargo run`, which would rebuild from an edited tree mid-way)
bin="${GRANHYDRO_BIN:-$(cargo metadata --format-version 1 --no-deps | sed -n 's/.*"target_directory":"\([^"]*\)".*/\1/p')/release/granhydro}"
granhydro() { "$bin" "$@"; }
# The runs go as one ensemble on every core (`simulate A.toml B.toml ... --threads N`, each file
# at its own seed): each run is the same, bit for bit, as `simulate FILE` alone, written to a
# scratch directory as STEM-seedK/ and moved to data/STEM/.
scratch=$(mktemp -d "${TMPDIR:-/tmp}/granhydro-report-sim.XXXXXX")
trap 'rm -rf "$scratch"' EXIT
ensemble() { # OUT_SUFFIX [ARGS...] -- SPEC...  (runs the specs whose data/NAME is missing)
  local suffix=$1; shift
  local args=() specs=() spec name
  while [ "$1" != "--" ]; do args+=("$1"); shift; done
  shift
  for spec in "$@"; do
    name=$(basename "$spec" .toml)$suffix
    if [ -f "examples/report/data/$name/summary.json" ] && [ "$force" != "--force" ]; then
      continue
    fi
    specs+=("$spec")
  done
  [ ${#specs[@]} -gt 0 ] || return 0
  local threads=${GRANHYDRO_THREADS:-$(nproc)}
  echo "simulating ${#specs[@]} beds on $threads threads" >&2
  rm -rf "$scratch"/*
  # --threads makes even one file an ensemble, so every run lands in STEM-seedK/
  granhydro simulate "${specs[@]}" "${args[@]}" --threads "$threads" \
    --output "$scratch" --format json >/dev/null
  for spec in "${specs[@]}"; do
    name=$(basename "$spec" .toml)
    local dir=examples/report/data/$name$suffix
    rm -rf "$dir"
    mv "$scratch/$name"-seed*/ "$dir"
    trim "$dir"
  done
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
ensemble "" -- examples/report/sim/*.toml
ensemble -seed2 --seeds 2 -- examples/report/sim/n60g15.toml
