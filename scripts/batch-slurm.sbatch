#!/usr/bin/env bash
# An `envmap batch` manifest as a Slurm job array, one shard per array task:
#
#   sbatch --array=0-15 scripts/batch-slurm.sbatch MANIFEST [LOGDIR]
#   sbatch --dependency=afterany:JOBID --wrap "envmap batch --report LOGDIR/*.jsonl --manifest MANIFEST"
#
# Each task runs the shard SLURM_ARRAY_TASK_ID of SLURM_ARRAY_TASK_COUNT (envmap batch reads
# them; any --array range and step works, e.g. 1-64 or 0-30:2) and appends its records to
# LOGDIR/task-ID.jsonl (default batch-logs, relative to the submission folder). A task whose
# shard has a failed job exits 7, so Slurm marks it FAILED; submitting the same array again
# reruns only the jobs whose outputs are not up to date. Paths in the manifest are relative to
# the submission folder (Slurm's working directory), which must be on a file system every node
# sees. $ENVMAP names the tool (default: envmap on the PATH).
#SBATCH --job-name=envmap-batch
#SBATCH --cpus-per-task=1
#SBATCH --output=envmap-batch-%A_%a.out
set -euo pipefail
manifest=${1:?usage: sbatch --array=0-N scripts/batch-slurm.sbatch MANIFEST [LOGDIR]}
logdir=${2:-batch-logs}
: "${SLURM_ARRAY_TASK_ID:?run this as a job array: sbatch --array=0-N ...}"
mkdir -p "$logdir"
exec "${ENVMAP:-envmap}" batch "$manifest" --log "$logdir/task-$SLURM_ARRAY_TASK_ID.jsonl" --quiet
