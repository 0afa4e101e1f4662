#!/usr/bin/env bash
# One shard of a sweep per task of a Slurm job array. Submit with submit.sh (which also
# queues the merge), or by hand:
#   sbatch --array=1-16 examples/cluster/sweep.slurm examples/sweeps/n60-layers-heat.toml parts
# Each task runs `granhydro sweep --shard I/N` on all the cores Slurm gives it. A task that hits
# its time limit gets SIGTERM: the rows it finished stay in its .partial file, and the task
# requeued or run again continues them (--resume).
#SBATCH --job-name=granhydro-sweep
#SBATCH --cpus-per-task=8
#SBATCH --time=01:00:00
#SBATCH --signal=TERM@60
#SBATCH --requeue
#SBATCH --output=granhydro-sweep-%A_%a.log
set -euo pipefail
sweep=${1:?usage: sbatch --array=1-N sweep.slurm SWEEP.toml PARTS_DIR}
parts=${2:?usage: sbatch --array=1-N sweep.slurm SWEEP.toml PARTS_DIR}
granhydro=${GRANHYDRO:-granhydro}
mkdir -p "$parts"
i=${SLURM_ARRAY_TASK_ID:?run as a job array (sbatch --array=1-N)}
n=${SLURM_ARRAY_TASK_COUNT:?run as a job array (sbatch --array=1-N)}
exec "$granhydro" sweep "$sweep" --shard "$i/$n" --threads "${SLURM_CPUS_PER_TASK:-1}" \
    --output "$parts/part-$i-of-$n.csv" --resume
