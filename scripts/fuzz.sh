#!/usr/bin/env bash
# Fuzzes every reader of user input with libFuzzer (docs/reliability.md):
# builds mobman_fuzz in the sanitizer build (build-sanitize/: clang,
# AddressSanitizer, UndefinedBehaviorSanitizer, libFuzzer's coverage; the
# same tree as scripts/test.sh --sanitize), runs each target from its seeds
# (the project's own files), the inputs of earlier findings
# (tests/fuzz/regressions/<target>/) and the corpus grown by earlier
# campaigns (build-sanitize/fuzz/corpus/<target>/), two at a time, and
# writes build-sanitize/fuzz/fuzz-report.json and a table.
# Usage: bash scripts/fuzz.sh [--seconds N] [--target NAME] [--seed N]
#   --seconds N   per target (default 20: the CI campaign, about 2.5 min);
#                 a longer campaign: --seconds 1800
#   --seed N      libFuzzer's random seed (default 1, so that a campaign
#                 repeats the same mutations; 0: a new seed every run)
#   --target NAME only this target (names: MOBMAN_FUZZ_LIST=1 build-sanitize/tests/fuzz/mobman_fuzz)
# Exit status 1 if any target found a crash, a leak, a timeout or an
# out-of-memory; the input is in build-sanitize/fuzz/artifacts/<target>/.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
. "$here/scripts/lib/common.sh"
build="$here/build-sanitize"
out="$build/fuzz"
seconds=20
seed=1
only=""
while [ $# -gt 0 ]; do
  case "$1" in
    --seconds) seconds="${2:?--seconds needs a number}"; shift 2 ;;
    --target) only="${2:?--target needs a name}"; shift 2 ;;
    --seed) seed="${2:?--seed needs a number}"; shift 2 ;;
    *) echo "usage: bash scripts/fuzz.sh [--seconds N] [--target NAME] [--seed N]" >&2; exit 2 ;;
  esac
done
case "$seconds" in '' | *[!0-9]*) echo "fuzz.sh: --seconds '$seconds' is not a whole number" >&2; exit 2 ;; esac
case "$seed" in '' | *[!0-9]*) echo "fuzz.sh: --seed '$seed' is not a whole number" >&2; exit 2 ;; esac

stage "install-deps" bash "$here/scripts/install-deps.sh"
stage "configure (sanitizers)" configure_sanitize "$here" "$build"
stage "build mobman_fuzz" cmake --build "$build" -j"$(nproc)" --target mobman_fuzz
mkdir -p "$out"
fuzzer="$build/tests/fuzz/mobman_fuzz"

targets=()
declare -A seeds
while read -r name list; do
  if [ -z "$only" ] || [ "$only" = "$name" ]; then
    targets+=("$name")
    seeds[$name]="$list"
  fi
done < <(MOBMAN_FUZZ_LIST=1 "$fuzzer")
if [ ${#targets[@]} -eq 0 ]; then
  echo "fuzz.sh: no target named '$only'" >&2
  exit 2
fi

sanitizer_environment
run_target() {
  local name="$1"
  local corpus="$out/corpus/$name" seed_dir="$out/seeds/$name"
  local artifacts="$out/artifacts/$name/"
  # The findings of an earlier campaign move to earlier-artifacts/ (kept,
  # not counted): this campaign's findings are its own.
  if [ -n "$(find "$artifacts" -type f 2>/dev/null)" ]; then
    mkdir -p "$out/earlier-artifacts/$name"
    mv "$artifacts"* "$out/earlier-artifacts/$name/"
  fi
  mkdir -p "$corpus" "$artifacts"
  rm -rf "$seed_dir"
  mkdir -p "$seed_dir"
  local s
  IFS=';' read -r -a list <<<"${seeds[$name]}"
  for s in "${list[@]}"; do cp "$here/$s" "$seed_dir/"; done
  if [ -d "$here/tests/fuzz/regressions/$name" ]; then
    cp "$here/tests/fuzz/regressions/$name/"* "$seed_dir/" 2>/dev/null || true
  fi
  # -timeout: one input may take 10 s (a sweep file validating 100000
  # points); -rss_limit_mb: an input that needs more memory is a finding.
  MOBMAN_FUZZ_TARGET="$name" "$fuzzer" "$corpus" "$seed_dir" -max_total_time="$seconds" -seed="$seed" \
    -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 -artifact_prefix="$artifacts" \
    >"$out/fuzz-$name.log" 2>&1
}

status=0
pids=()
names=()
for name in "${targets[@]}"; do
  run_target "$name" &
  pids+=($!)
  names+=("$name")
  # Two at a time (one per core).
  if [ ${#pids[@]} -ge "$(nproc)" ]; then
    wait "${pids[0]}" || status=1
    pids=("${pids[@]:1}")
  fi
done
for p in "${pids[@]}"; do wait "$p" || status=1; done

# The report: libFuzzer's final statistics of each target.
/usr/bin/python3 - "$out" "$seconds" "$(clang++ --version | head -1)" "${targets[@]}" <<'PY'
import json, os, re, sys
build, seconds, compiler, names = sys.argv[1], int(sys.argv[2]), sys.argv[3], sys.argv[4:]
rows = []
for name in names:
    stats = {}
    with open(os.path.join(build, f"fuzz-{name}.log"), errors="replace") as f:
        for line in f:
            m = re.match(r"stat::(\w+):\s*(\d+)", line)
            if m:
                stats[m.group(1)] = int(m.group(2))
    count = lambda d: len(os.listdir(os.path.join(build, d, name)))
    rows.append({"target": name,
                 "executions": stats.get("number_of_executed_units"),
                 "executions_per_second": stats.get("average_exec_per_sec"),
                 "new_units": stats.get("new_units_added"),
                 "peak_rss_mb": stats.get("peak_rss_mb"),
                 "corpus_files": count("corpus"),
                 "findings": count("artifacts")})
report = os.path.join(build, "fuzz-report.json")
with open(report + ".partial", "w") as f:
    json.dump({"seconds_per_target": seconds, "compiler": compiler, "targets": rows}, f, indent=2)
    f.write("\n")
os.replace(report + ".partial", report)
print(f"{'target':18} {'executions':>11} {'exec/s':>8} {'corpus':>7} {'peak MB':>8} {'findings':>8}")
for r in rows:
    print(f"{r['target']:18} {r['executions'] or 0:>11} {r['executions_per_second'] or 0:>8} "
          f"{r['corpus_files']:>7} {r['peak_rss_mb'] or 0:>8} {r['findings']:>8}")
print(f"report: {report}")
PY
for name in "${targets[@]}"; do
  if [ -n "$(find "$out/artifacts/$name" -type f)" ]; then
    status=1
    echo "fuzz.sh: finding(s) of $name (log: build-sanitize/fuzz/fuzz-$name.log):" >&2
    find "$out/artifacts/$name" -type f | sed 's/^/  /' >&2
  fi
done
exit $status
