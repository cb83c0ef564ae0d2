#!/bin/bash
# A sweep spread over a SLURM job array: one shard per array task, then one merge job.
#
#   sbatch --array=1-8 docs/sweep-slurm.sh docs/sweep-example.toml runs/my-sweep
#   # when every task has finished (or chain it: sbatch --dependency=afterok:<jobid> ...):
#   ctf sweep --merge runs/my-sweep/shard-* --out runs/my-sweep
#
# A requeued or restarted task resumes its shard from its cells' checkpoints.
#SBATCH --job-name=ctf-sweep
#SBATCH --cpus-per-task=16
#SBATCH --time=12:00:00
#SBATCH --output=ctf-sweep-%A_%a.log
set -euo pipefail
SWEEP=${1:?usage: sbatch --array=1-N sweep-slurm.sh SWEEP.toml OUT}
OUT=${2:?usage: sbatch --array=1-N sweep-slurm.sh SWEEP.toml OUT}
CTF=${CTF:-ctf}
K=${SLURM_ARRAY_TASK_ID:?run under sbatch --array=1-N}
N=${SLURM_ARRAY_TASK_COUNT:?run under sbatch --array=1-N}
DIR="$OUT/shard-$K"
RESUME=()
[ -f "$DIR/sweep.json" ] && RESUME=(--resume)
exec "$CTF" sweep "$SWEEP" --shard "$K/$N" --out "$DIR" --quiet --threads "${SLURM_CPUS_PER_TASK:-1}" "${RESUME[@]}"
