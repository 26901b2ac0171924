#!/bin/sh
# make cross-test: runs each cross-built cmocka test under qemu user-mode emulation and
# closes with "N passed, M failed" like tools/run_tests.sh; exit 1 on any failure.
# Usage: tools/cross/run_qemu.sh QEMU LD_PREFIX LIB TEST_BIN...
set -u
qemu=$1 prefix=$2 lib=$3
shift 3
command -v "$qemu" >/dev/null 2>&1 || { echo "cross-test: $qemu not found (Debian qemu-user)"; exit 1; }
echo "cross-test: $(readelf -h "$lib" 2>/dev/null | sed -n 's/^ *Machine: *//p' | head -1) objects in $lib"
echo "cross-test: $(file -b "$1" | cut -d, -f1-2), run by $qemu -L $prefix"
pass=0 fail=0 failed=""
for t in "$@"; do
  echo "=== $t"
  out=$("$qemu" -L "$prefix" "$t" 2>&1); rc=$?
  printf '%s\n' "$out" | grep -E '^\[  (PASSED|FAILED) |^\[  FAILED  \] [a-z]' || printf '%s\n' "$out" | tail -5
  p=$(printf '%s\n' "$out" | sed -n 's/^\[  PASSED  \] \([0-9]*\) test.*/\1/p' | tail -1)
  f=$(printf '%s\n' "$out" | sed -n 's/^\[  FAILED  \] \([0-9]*\) test.*/\1/p' | tail -1)
  pass=$((pass + ${p:-0})); fail=$((fail + ${f:-0}))
  if [ "$rc" -ne 0 ] && [ "${f:-0}" -eq 0 ]; then fail=$((fail + 1)); fi
  [ "$rc" -ne 0 ] && failed="$failed $(basename "$t")"
done
echo
[ -n "$failed" ] && echo "failing:$failed"
echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ] && [ -z "$failed" ]
