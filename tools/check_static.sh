#!/bin/sh
# Static guarantees of the core: libhpfc.a references no allocator and no stdio, and
# the worst stack depth reachable from hpfc_step (gcc -fcallgraph-info=su) is bounded.
# Usage: tools/check_static.sh NM LIB OBJDIR STACK_BOUND_BYTES
set -u
nm=$1 lib=$2 objdir=$3 bound=$4
fail=0
bad=$($nm -u "$lib" | awk '{print $NF}' | grep -E '^(malloc|calloc|realloc|free|aligned_alloc|posix_memalign|printf|fprintf|sprintf|snprintf|vprintf|vfprintf|puts|fputs|putchar|fputc|fopen|fclose|fwrite|fread|fflush|perror|abort|exit|_exit|__printf_chk|__fprintf_chk|__sprintf_chk|__snprintf_chk|stdout|stderr)$' | sort -u)
if [ -n "$bad" ]; then
  echo "check-static: $lib references:" $bad
  fail=1
else
  echo "check-static: $lib references no heap, stdio or process-exit symbols"
fi
def=$($nm -g --defined-only "$lib" 2>/dev/null | awk 'NF==3 {print $3}' | sort -u)
und=$($nm -u "$lib" | awk 'NF>=2 {print $NF}' | sort -u | grep -vxF "$def" | tr '\n' ' ')
echo "check-static: external symbols used by the core: $und"
res=$(awk -f tools/stack_depth.awk -v root=hpfc_step "$objdir"/*.ci)
echo "check-static: $res"
depth=$(printf '%s\n' "$res" | sed -n 's/.*worst stack \([0-9]*\) bytes.*/\1/p')
case "$res" in *unbounded*|*dynamic*|*recursion*) fail=1 ;; esac
if [ -z "$depth" ]; then
  echo "check-static: could not compute the stack depth of hpfc_step"; fail=1
elif [ "$depth" -gt "$bound" ]; then
  echo "check-static: hpfc_step stack $depth bytes exceeds the bound $bound"; fail=1
else
  echo "check-static: hpfc_step stack $depth bytes <= bound $bound bytes"
fi
exit $fail
