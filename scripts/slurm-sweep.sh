#!/usr/bin/env bash
# A mobman sweep spread over a Slurm job array: each array task runs one
# disjoint shard of the sweep on its node, then a dependent job merges the
# parts into one table. Submit from the directory that holds the sweep file:
#
#   bash scripts/slurm-sweep.sh SWEEP_FILE OUT_DIR [TASKS] [CPUS_PER_TASK]
#
# TASKS (default 8) shards, CPUS_PER_TASK (default 2) runs at a time in each.
# The parts go to OUT_DIR/part-K, the merged table to OUT_DIR/merged; every
# run's directory and log stay in its part. mobman must be on PATH on the
# nodes (or set MOBMAN to its path). docs/sweeps.md.
set -euo pipefail
if [ $# -lt 2 ]; then
  echo "usage: bash scripts/slurm-sweep.sh SWEEP_FILE OUT_DIR [TASKS] [CPUS_PER_TASK]" >&2
  exit 2
fi
sweep="$(realpath "$1")"
out="$(realpath -m "$2")"
tasks="${3:-8}"
cpus="${4:-2}"
mobman="${MOBMAN:-mobman}"
if [ ! -f "$sweep" ]; then
  echo "slurm-sweep: sweep file '$sweep' not found" >&2
  exit 2
fi
if [ -e "$out" ] && [ -n "$(ls -A "$out" 2>/dev/null)" ]; then
  echo "slurm-sweep: '$out' exists and is not empty; choose another OUT_DIR" >&2
  exit 2
fi
mkdir -p "$out/slurm"
# The sweep file is checked (and its points counted) before anything is queued.
"$mobman" sweep "$sweep" --shard "1/$tasks" --out "$out/check" --quiet --jobs 1 --dry-run
rm -rf "$out/check"
array=$(sbatch --parsable --array="1-$tasks" --cpus-per-task="$cpus" \
  --job-name=mobman-sweep --output="$out/slurm/part-%a.out" \
  --wrap="\"$mobman\" sweep \"$sweep\" --shard \"\${SLURM_ARRAY_TASK_ID}/$tasks\" --jobs $cpus --quiet --no-plots --out \"$out/part-\${SLURM_ARRAY_TASK_ID}\"")
parts=""
for k in $(seq 1 "$tasks"); do parts="$parts \"$out/part-$k\""; done
sbatch --dependency="afterany:$array" --job-name=mobman-merge \
  --output="$out/slurm/merge.out" --wrap="\"$mobman\" merge $parts --out \"$out/merged\""
echo "submitted array job $array ($tasks shards) and its merge; results in $out/merged"
