#!/bin/sh
# make bench: installs g++ and Eigen 3 when root (else prints the apt-get line), or runs
# the comparison (agreement, interleaved time per step, allocations) and, with valgrind,
# the instructions per step of each implementation.
# Usage: run_bench.sh deps | run_bench.sh run BENCH_BIN STATES CALLS MIN_RATIO_DYN MIN_RATIO_FIX
set -u
case "${1:-}" in
deps)
  missing=""
  for p in g++ libeigen3-dev; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing="$missing $p"
  done
  [ -z "$missing" ] && exit 0
  if [ "$(id -u)" -eq 0 ] && command -v apt-get >/dev/null 2>&1; then
    echo "bench: installing$missing"
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends $missing >/dev/null ||
      { echo "bench: apt-get install$missing failed" >&2; exit 1; }
  else
    echo "bench: missing packages:$missing" >&2
    echo "run as root:  apt-get update && apt-get install -y$missing" >&2
    exit 1
  fi
  exit 0 ;;
run) ;;
*) echo "usage: run_bench.sh deps | run BENCH_BIN STATES CALLS MIN_DYN MIN_FIX" >&2; exit 2 ;;
esac
bin=$2 states=$3 calls=$4 min_dyn=$5 min_fix=$6
model=$(sed -n 's/^model name[[:space:]]*: //p' /proc/cpuinfo 2>/dev/null | head -1)
echo "machine: ${model:-unknown}; nproc $(nproc 2>/dev/null || echo ?); kernel $(uname -sr)"
echo "compilers: $(${CC:-gcc} --version | head -1); $(${CXX:-g++} --version | head -1)"
echo
"$bin" "$states" "$calls" "$min_dyn" "$min_fix"
rc=$?
if command -v valgrind >/dev/null 2>&1; then
  echo
  echo "instructions per step on the recorded run (callgrind, one pass of the states):"
  n=$(od -An -tu4 -j12 -N4 "$states" | tr -d ' ')
  base=""
  for k in hpfc dyn fix pad; do
    f=$(dirname "$bin")/callgrind.$k.out
    valgrind --tool=callgrind --toggle-collect=bench_step_$k --callgrind-out-file="$f" \
      "$bin" "$states" --one "$k" "$n" >/dev/null 2>&1 || { echo "$k: valgrind failed"; rc=1; continue; }
    ir=$(sed -n 's/^totals: *//p' "$f")
    per=$((ir / n))
    [ -z "$base" ] && base=$per
    awk -v k="$k" -v p="$per" -v b="$base" 'BEGIN { printf "  %-5s %8d Ir/step  %6.2fx hpfc\n", k, p, p / b }'
  done
else
  echo "(valgrind not installed: no instruction counts; apt-get install valgrind)"
fi
exit $rc
