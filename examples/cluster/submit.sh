#!/usr/bin/env bash
# Runs a sweep on a Slurm cluster in N shards and merges them:
#   examples/cluster/submit.sh SWEEP.toml N OUT.csv [MAP.svg]
# Set GRANHYDRO to the binary if it is not on PATH (e.g. GRANHYDRO=$PWD/target/release/granhydro).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
sweep=${1:?usage: submit.sh SWEEP.toml N OUT.csv [MAP.svg]}
n=${2:?}
out=${3:?}
map=${4:-}
parts="${out%.*}.parts"
array=$(sbatch --parsable --array="1-$n" "$here/sweep.slurm" "$sweep" "$parts")
sbatch --dependency="afterok:${array%%;*}" "$here/merge.slurm" "$sweep" "$parts" "$n" "$out" $map
echo "queued shards $array (1-$n) and their merge into $out"
