#!/bin/sh
# make cortex-m7: sizes (text, data, bss) of the freestanding core and its test image, the
# library functions it pulls in, its stack bound, and with qemu-system-arm the image run
# on an emulated Cortex-M7 (MPS2 AN500), compared with the same program on the host.
# Usage: tools/cross/m7_report.sh PREFIX LIB OBJDIR ELF MAP HOST_TWIN
set -u
prefix=$1 lib=$2 objdir=$3 elf=$4 map=$5 twin=$6
fail=0
echo "== Cortex-M7 (-mcpu=cortex-m7 -mfpu=fpv5-d16 -mfloat-abi=hard, -ffreestanding)"
echo "compiler: $(${prefix}gcc --version | head -1)"
echo
echo "library $lib, per object (bytes):"
"${prefix}size" -t "$lib" | sed 's/ (ex [^)]*)//'
echo
echo "test image $elf (vector table, startup, main, the core, newlib-nano libc/libm, libgcc):"
"${prefix}size" "$elf"
ctl=$("${prefix}nm" -S "$elf" | awk '$4 == "ctrl" { print $2 }')
[ -n "$ctl" ] && echo "of which hpfc_ctrl (the whole controller, a static in .bss): $(printf '%d' "0x$ctl") bytes; stack 16384"
echo
def=$("${prefix}nm" -g --defined-only "$lib" | awk 'NF==3 {print $3}' | sort -u)
ext=$("${prefix}nm" -u "$lib" | awk 'NF>=2 {print $NF}' | sort -u | grep -vxF "$def" | tr '\n' ' ')
echo "external symbols of the core: $ext"
bad=$(printf '%s\n' $ext | grep -E '^(malloc|calloc|realloc|free|_sbrk|sbrk|printf|puts|fopen|_write|_read|abort|exit)$' || true)
if [ -n "$bad" ]; then echo "the core needs an OS service: $bad"; fail=1; fi
echo "library members linked into the image (from the map; libhpfc.a's own left out):"
sed -n 's|^[^ ]*/\(lib[a-z_]*\.a\)(\([^)]*\))$|\1 \2|p' "$map" | grep -v '^libhpfc\.a ' |
  sed 's/ lib_a-/ /; s/\.o$//' | sort -u |
  awk '{ m[$1] = m[$1] " " $2 } END { for (l in m) printf "  %s:%s\n", l, m[l] }' | sort | fold -s -w 90
res=$(awk -f tools/stack_depth.awk -v root=hpfc_step "$objdir"/*.ci)
echo "stack: $res"
echo
if command -v qemu-system-arm >/dev/null 2>&1; then
  out=$(dirname "$elf")/m7.out
  # semihosting output comes on stderr; SYS_EXIT ends QEMU with the image's status
  timeout 60 qemu-system-arm -M mps2-an500 -cpu cortex-m7 -nographic -monitor none \
    -serial none -semihosting -kernel "$elf" > "$out" 2>&1
  rc=$?
  echo "QEMU mps2-an500 (Cortex-M7): exit $rc, $(grep -c '' "$out") periods printed"
  "$twin" > "$out.host"
  if [ "$rc" -eq 0 ] && cmp -s "$out" "$out.host"; then
    echo "qdd_c of all periods identical to the host build to 1e-12 rad/s^2: ok"
  else
    echo "Cortex-M7 run differs from the host build: FAILED"; diff "$out.host" "$out"; fail=1
  fi
else
  echo "qemu-system-arm not installed: image built, not run (as root: apt-get install -y qemu-system-arm)"
fi
exit $fail
