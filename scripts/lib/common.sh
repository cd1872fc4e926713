# Shared by the scripts: stage timing and the sanitizer build's configuration.
# Sourced, not run.

# stage NAME COMMAND...: runs COMMAND, then prints how long it took
# ("<script>: NAME: 42 s"); the exit status is COMMAND's.
stage() {
  local name="$1"
  shift
  local start=$SECONDS status=0
  "$@" || status=$?
  echo "$(basename "$0"): $name: $((SECONDS - start)) s" >&2
  return $status
}

# configure_sanitize SOURCE BUILD: the one sanitizer build, with clang:
# AddressSanitizer, UndefinedBehaviorSanitizer and libFuzzer's coverage in
# all of the project's code. Its test programs are the sanitized suite
# (scripts/test.sh --sanitize) and its mobman_fuzz is what scripts/fuzz.sh
# runs, so one build serves both. -O2: the suite under -O1 took 2.6 times
# as long (Eigen's expression templates need the inlining).
configure_sanitize() {
  CC=clang CXX=clang++ cmake -S "$1" -B "$2" -DMOBMAN_SANITIZE=ON -DMOBMAN_FUZZ=ON \
    -DMOBMAN_BUILD_TESTS=ON -DMOBMAN_BUILD_BENCHMARKS=OFF -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -gline-tables-only" >/dev/null
}

# The sanitizers' run-time options of the suite and the fuzzer: leaks are
# findings, and every report stops the program.
sanitizer_environment() {
  export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:strict_string_checks=1"
  export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
}
