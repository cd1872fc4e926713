#!/usr/bin/env bash
# The cluster path under a real Slurm: starts a one-node cluster
# (scripts/slurm-local.sh), runs scripts/slurm-sweep.sh on a four-point
# navigation sweep in three shards, waits for the array and its dependent
# merge, and checks that the merged table is byte for byte the one
# `mobman sweep` makes on this machine, that every shard ran as its own array
# task and wrote only its own points, and that the merge refuses a set of parts
# with one missing. Needs root and the packages of scripts/install-deps.sh.
#
#   bash scripts/test-slurm.sh [BUILD_DIR]   # default: build
#
# KEEP=1 keeps the work directory (its path is printed). Exit status 0:
# every check passed; 1: one failed (said); 2: bad usage.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
root="$PWD"
build="${1:-build}"
mobman="$(realpath -m "$build/studies/mobman")"
if [ ! -x "$mobman" ]; then
  echo "test-slurm: '$mobman' not found: build first (scripts/test.sh)" >&2
  exit 2
fi
work="$(mktemp -d /tmp/mobman-slurm.XXXXXX)"
cluster="$work/cluster"
cleanup() {
  bash "$root/scripts/slurm-local.sh" stop "$cluster" || true
  if [ "${KEEP:-0}" = 1 ]; then echo "test-slurm: kept $work"; else rm -rf "$work"; fi
}
trap cleanup EXIT
fail() {
  echo "test-slurm: FAILED: $*" >&2
  exit 1
}

bash scripts/slurm-local.sh start "$cluster"
export SLURM_CONF="$cluster/slurm.conf"

# The sweep of tests/studies/sweep_test.cc: two planners, two random draws.
"$mobman" plan --no-plots --scenario studies/scenarios/section5.yaml --out "$work/roadmap" \
  >"$work/plan.log" 2>&1 || fail "mobman plan (log: $work/plan.log)"
cat >"$work/s.yaml" <<EOF
study: navigate
args: [--t-max, "1.5", --roadmap, $work/roadmap/roadmap.json]
grid:
  run.planner: [fuzzy-band, dwa]
random:
  count: 2
  seed: 5
  integer:
    sonar.seed: [1, 1000]
  uniform:
    platform.max_speed: [0.2, 0.4]
EOF

(cd "$work" && MOBMAN="$mobman" bash "$root/scripts/slurm-sweep.sh" s.yaml out 3 1) \
  || fail "slurm-sweep.sh did not submit"
# Every job leaves the queue (a run takes seconds; 600 s is a stuck queue).
for _ in $(seq 1 600); do
  [ -z "$(squeue --noheader)" ] && break
  sleep 1
done
if [ -n "$(squeue --noheader)" ]; then
  squeue >&2
  fail "jobs still queued after 600 s"
fi

# The same sweep on this machine, without Slurm.
"$mobman" sweep "$work/s.yaml" --quiet --no-plots --jobs 2 --out "$work/local" \
  >"$work/local.log" 2>&1 || fail "the local sweep (log: $work/local.log)"
for f in results.csv aggregate.csv; do
  [ -f "$work/out/merged/$f" ] || fail "no merged $f (merge log: $(cat "$work/out/slurm/merge.out" 2>/dev/null))"
  cmp -s "$work/out/merged/$f" "$work/local/$f" \
    || fail "the merged $f differs from the local sweep's"
done
# Each array task ran one shard: its own log, its own points, none twice.
rows=0
for k in 1 2 3; do
  [ -f "$work/out/slurm/part-$k.out" ] || fail "no log of array task $k"
  [ -f "$work/out/part-$k/results.csv" ] || fail "shard $k wrote no results"
  rows=$((rows + $(tail -n +2 "$work/out/part-$k/results.csv" | wc -l)))
done
[ "$rows" -eq 4 ] || fail "the shards hold $rows rows, not the sweep's 4"
tasks="$(grep -c 'sched: Allocate JobId=[0-9]*_[0-9]' "$cluster/slurmctld.log" || true)"
[ "$tasks" -eq 3 ] || fail "the controller allocated $tasks array tasks, not 3"
# The merge of an incomplete set is refused, naming the missing shard.
if "$mobman" merge "$work/out/part-1" "$work/out/part-3" --out "$work/m2" >"$work/m2.log" 2>&1; then
  fail "a merge without shard 2 was accepted"
fi
grep -q "missing" "$work/m2.log" || fail "the refused merge does not say what is missing: $(cat "$work/m2.log")"
echo "test-slurm: the sweep under Slurm (3 array tasks and the merge) equals the local sweep"
