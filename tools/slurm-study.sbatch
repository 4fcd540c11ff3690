#!/usr/bin/env bash
# One shard of an hcsl study per Slurm array task (docs/cluster.md). Submit with as many tasks
# as shards, then merge once all have finished:
#   jid=$(sbatch --parsable --array=1-8 tools/slurm-study.sbatch STUDY.json out/run)
#   sbatch --dependency=afterok:$jid --wrap "hcsl study merge out/run-shard*-of-8 -o out/run"
# Task K of N (K counted from the array's first index, whatever it is: --array=0-7 works too)
# writes OUT_PREFIX-shardK-of-N with `hcsl study --shard K/N`; a task that is requeued or
# rerun resumes its shard. HCSL names the hcsl binary (default: hcsl on PATH).
#SBATCH --job-name=hcsl-study
#SBATCH --cpus-per-task=4
#SBATCH --output=hcsl-study-%A_%a.log
set -eu
if [ $# -ne 2 ]; then
  echo "usage: sbatch --array=1-N $0 STUDY.json OUT_PREFIX" >&2
  exit 2
fi
study=$1
prefix=$2
: "${SLURM_ARRAY_TASK_ID:?not an array task: submit with sbatch --array=1-N}"
: "${SLURM_ARRAY_TASK_COUNT:?not an array task: submit with sbatch --array=1-N}"
k=$((SLURM_ARRAY_TASK_ID - ${SLURM_ARRAY_TASK_MIN:-1} + 1))
n=$SLURM_ARRAY_TASK_COUNT
exec "${HCSL:-hcsl}" -q --threads "${SLURM_CPUS_PER_TASK:-1}" study "$study" \
  -o "$prefix-shard$k-of-$n" --shard "$k/$n" --no-plots
