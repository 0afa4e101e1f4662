#!/usr/bin/env bash
# Joins the N shard outputs of sweep.slurm into the unsharded result (byte for byte what one
# `granhydro sweep SWEEP.toml` writes) and draws its phase map. Queued by submit.sh after every
# task of the array has succeeded.
#SBATCH --job-name=granhydro-sweep-merge
#SBATCH --cpus-per-task=1
#SBATCH --time=00:15:00
#SBATCH --output=granhydro-sweep-merge-%j.log
set -euo pipefail
sweep=${1:?usage: sbatch merge.slurm SWEEP.toml PARTS_DIR N OUT.csv [MAP.svg]}
parts=${2:?}
n=${3:?}
out=${4:?}
map=${5:-}
granhydro=${GRANHYDRO:-granhydro}
files=()
for i in $(seq 1 "$n"); do files+=("$parts/part-$i-of-$n.csv"); done
"$granhydro" sweep merge "$sweep" --output "$out" "${files[@]}"
if [ -n "$map" ]; then
    "$granhydro" sweep plot "$sweep" "$out" --plot "$map"
fi
