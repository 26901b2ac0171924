#!/bin/sh
# make fuzz: runs each libFuzzer harness for SECONDS with its committed corpus (read
# only) and writes what it finds to DIR/new/NAME (the scratch corpus), crashes to
# DIR/artifacts/, logs to DIR/logs/. At most JOBS harnesses at once. Prints one line per
# harness (executions, coverage, corpus) and exits 1 if any harness failed.
# Usage: tests/fuzz/run.sh DIR SECONDS JOBS NAME...   (from the repository root)
# FUZZ_RUNS=N in the environment stops each harness after N executions instead (the
# campaign's figure is a count, and a count does not depend on what else the machine runs).
set -u
dir=$1 secs=$2 jobs=$3
runs=${FUZZ_RUNS:-}
shift 3
[ "$jobs" -ge 1 ] 2>/dev/null || jobs=1
mkdir -p "$dir/new" "$dir/artifacts" "$dir/logs"

# Longest input per harness: room for a buffered RDT datagram (1 + 40 x 36 bytes), HPJ
# sessions, CAN op streams, and text files with a line past the 1023-byte limit.
max_len() {
  case $1 in
    rdt) echo 2048 ;;
    jproto) echo 2048 ;;
    cia402) echo 4096 ;;
    *) echo 4096 ;;
  esac
}

# Extra read-only seed directories: the real files the parsers exist for.
seeds() {
  case $1 in
    scenario) echo sim/scenarios ;;
    csv) echo tests/data ;;
    *) ;;
  esac
}

run_one() {
  n=$1
  bin=$dir/fuzz_$n
  mkdir -p "$dir/new/$n"
  dict=
  [ -f "tests/fuzz/$n.dict" ] && dict="-dict=tests/fuzz/$n.dict"
  limit="-max_total_time=$secs"
  [ -n "$runs" ] && limit="-runs=$runs"
  # stdin from /dev/null: a harness input that names /dev/stdin must not wait on a tty.
  # shellcheck disable=SC2046
  "$bin" "$limit" -max_len="$(max_len "$n")" -timeout=10 -rss_limit_mb=2048 \
    -print_final_stats=1 -artifact_prefix="$dir/artifacts/$n-" $dict \
    "$dir/new/$n" "tests/fuzz/corpus/$n" $(seeds "$n") </dev/null >"$dir/logs/$n.log" 2>&1
  echo $? >"$dir/logs/$n.rc"
}

running=0
for n in "$@"; do
  if [ ! -x "$dir/fuzz_$n" ]; then
    echo "fuzz: $dir/fuzz_$n missing (make fuzz-build)" >&2
    echo 2 >"$dir/logs/$n.rc"
    continue
  fi
  if [ -n "$runs" ]; then echo "== fuzz_$n: $runs executions"; else echo "== fuzz_$n: ${secs} s"; fi
  run_one "$n" &
  running=$((running + 1))
  if [ "$running" -ge "$jobs" ]; then
    wait
    running=0
  fi
done
wait

failed=0
printf '%-9s %5s %12s %9s %7s %7s %s\n' harness rc execs exec/s cov ft corpus
for n in "$@"; do
  log=$dir/logs/$n.log
  rc=$(cat "$dir/logs/$n.rc" 2>/dev/null || echo 2)
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" 2>/dev/null | tail -1)
  eps=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" 2>/dev/null | tail -1)
  last=$(grep -E '^#[0-9]+' "$log" 2>/dev/null | grep 'cov:' | tail -1)
  cov=$(printf '%s\n' "$last" | sed -n 's/.* cov: \([0-9]*\).*/\1/p')
  ft=$(printf '%s\n' "$last" | sed -n 's/.* ft: \([0-9]*\).*/\1/p')
  corp=$(printf '%s\n' "$last" | sed -n 's/.* corp: \([0-9]*\/[0-9]*[a-zA-Z]*\).*/\1/p')
  printf '%-9s %5s %12s %9s %7s %7s %s\n' "$n" "$rc" "${execs:-?}" "${eps:-?}" "${cov:-?}" \
    "${ft:-?}" "${corp:-?}"
  if [ "$rc" -ne 0 ]; then
    failed=1
    echo "fuzz_$n FAILED (exit $rc); log $log; artifacts:" >&2
    ls "$dir/artifacts/" 2>/dev/null | grep "^$n-" | sed "s|^|  $dir/artifacts/|" >&2
    grep -m 3 -E 'contract violated|ERROR:|runtime error' "$log" >&2
  fi
done
echo "new inputs: $dir/new/NAME; merge into tests/fuzz/corpus with make fuzz-merge"
exit $failed
