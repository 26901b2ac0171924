#!/bin/sh
# make wcet: machine, struct sizes, stack bound, wall-clock timing of every class and part,
# then callgrind's exact instruction count of every step. Exit 1 if the run's median, the
# worst count, the worst/typical ratio or the stack exceed their bounds (docs/timing.md).
# Usage: run_wcet.sh WCET_BIN CG_BIN STATES OBJDIR OUTDIR CALLS BUDGET_NS MAX_INSN MAX_RATIO STACK_BOUND
set -u
wcet=$1 cg=$2 states=$3 objdir=$4 out=$5 calls=$6 budget=$7 max_insn=$8 max_ratio=$9
shift 9
stack_bound=$1
fail=0
mkdir -p "$out/cg"

echo "== machine"
model=$(sed -n 's/^model name[[:space:]]*: //p' /proc/cpuinfo 2>/dev/null | head -1)
echo "cpu: ${model:-unknown}; nproc $(nproc 2>/dev/null || echo ?); kernel $(uname -sr); $(uname -m)"
echo "compiler: $(${CC:-gcc} --version 2>/dev/null | head -1)"
echo "clocksource: $(cat /sys/devices/system/clocksource/clocksource0/current_clocksource 2>/dev/null || echo unknown)"
if grep -q hypervisor /proc/cpuinfo 2>/dev/null; then
  echo "virtual machine: yes (wall-clock tails include the hypervisor's preemptions)"
fi

echo
echo "== static sizes"
"$wcet" sizes || fail=1

echo
echo "== stack of hpfc_step (gcc -fcallgraph-info=su, tools/stack_depth.awk)"
res=$(awk -f tools/stack_depth.awk -v root=hpfc_step "$objdir"/*.ci)
echo "$res"
depth=$(printf '%s\n' "$res" | sed -n 's/.*worst stack \([0-9]*\) bytes.*/\1/p')
if [ -z "$depth" ] || [ "$depth" -gt "$stack_bound" ]; then
  echo "stack: FAILED (${depth:-?} bytes, bound $stack_bound)"; fail=1
else
  echo "stack: $depth bytes <= $stack_bound bytes: ok"
fi
echo "heap: $(nm -u "$objdir"/*.o 2>/dev/null | awk '{print $NF}' | grep -cE '^(malloc|calloc|realloc|free|aligned_alloc|posix_memalign)$') allocator references in the core objects"

echo
echo "== wall clock ($calls calls per row)"
"$wcet" time "$states" "$calls" "$budget"
rc=$?
case $rc in
  0) ;;
  3) echo "wall clock: the median exceeds WCET_BUDGET_NS=$budget"; fail=1 ;;
  *) echo "wall clock: FAILED (exit $rc)"; fail=1 ;;
esac

echo
echo "== instructions per step (valgrind --tool=callgrind, one dump per hpfc_step call)"
if ! command -v valgrind >/dev/null 2>&1; then
  if [ "$(id -u)" -eq 0 ] && command -v apt-get >/dev/null 2>&1; then
    echo "installing valgrind"
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends valgrind >/dev/null ||
      { echo "apt-get install valgrind failed"; exit 1; }
  else
    echo "valgrind missing; run as root:  apt-get install -y valgrind"; exit 1
  fi
fi
echo "$(valgrind --version); binary $cg built with WCET_CG_CFLAGS (no AVX-512: valgrind 3.19 cannot decode it)"
printf '%-22s %6s %10s %8s %8s %8s\n' class steps "total Ir" "mean" "max" "max/typ"
"$cg" list "$states" > "$out/cg/classes.txt" || { echo "listing the classes failed"; exit 1; }
: > "$out/cg/per_class.txt"
while IFS="$(printf '\t')" read -r name count what; do
  f="$out/cg/$(printf '%s' "$name" | tr '/' '_').out"
  # One pass over the class: every state counted once. --dump-after writes one part per
  # call, so the maximum is over single steps, not an average.
  valgrind --tool=callgrind --toggle-collect=hpfc_step --collect-atstart=no \
    --dump-after=hpfc_step --combine-dumps=yes --dump-instr=no \
    --callgrind-out-file="$f" "$cg" class "$states" "$name" "$count" >/dev/null 2>"$f.log" ||
    { echo "$name: valgrind failed, see $f.log"; fail=1; continue; }
  awk -v name="$name" -v want="$count" '/^totals:/ && $2 > 0 { s += $2; n++; if ($2 > m) m = $2 }
    END { if (n != want) { printf "%s: %d steps counted, %d expected\n", name, n, want; exit 1 }
          printf "%s %d %d %.0f %d\n", name, n, s, s / n, m }' "$f" >> "$out/cg/per_class.txt" ||
    { tail -1 "$out/cg/per_class.txt"; fail=1; }
  rm -f "$f" "$f.log"
done < "$out/cg/classes.txt"
typ=$(awk '$1 == "run" { print $4 }' "$out/cg/per_class.txt")
awk -v typ="$typ" '{ printf "%-22s %6d %10d %8d %8d %8.2f\n", $1, $2, $3, $4, $5, $5 / typ }' \
  "$out/cg/per_class.txt"
worst=$(awk 'BEGIN { m = 0 } { if ($5 > m) { m = $5; c = $1 } } END { print m, c }' "$out/cg/per_class.txt")
worst_ir=${worst% *}
worst_class=${worst#* }
ratio=$(awk -v w="$worst_ir" -v t="$typ" 'BEGIN { printf "%.2f", w / t }')
echo "typical in-contact step (mean over the recorded run): $typ Ir"
echo "worst single step: $worst_ir Ir ($worst_class), $ratio x typical"
if [ "$worst_ir" -gt "$max_insn" ]; then
  echo "instructions: FAILED, worst $worst_ir > WCET_MAX_INSN=$max_insn"; fail=1
else
  echo "instructions: worst $worst_ir <= WCET_MAX_INSN=$max_insn: ok"
fi
if awk -v r="$ratio" -v m="$max_ratio" 'BEGIN { exit !(r > m) }'; then
  echo "ratio: FAILED, worst/typical $ratio > WCET_MAX_RATIO=$max_ratio"; fail=1
else
  echo "ratio: worst/typical $ratio <= WCET_MAX_RATIO=$max_ratio: ok"
fi
# A full profile of the typical and the worst class, for callgrind_annotate.
for c in run "$worst_class"; do
  f="$out/callgrind.$(printf '%s' "$c" | tr '/' '_').out"
  n=$(awk -v c="$c" -F '\t' '$1 == c { print $2 }' "$out/cg/classes.txt")
  valgrind --tool=callgrind --toggle-collect=hpfc_step --callgrind-out-file="$f" \
    "$cg" class "$states" "$c" "$n" >/dev/null 2>&1 && echo "profile: callgrind_annotate --inclusive=yes $f"
done

echo
if [ "$fail" -eq 0 ]; then echo "wcet: all bounds met"; else echo "wcet: FAILED (see above)"; fi
exit $fail
