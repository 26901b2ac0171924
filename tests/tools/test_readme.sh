#!/bin/sh
# The README's C example must compile against the public headers with the core's
# warning set, and link against the library: documentation that cannot drift.
build=${BUILD:-build}
pass=0; fail=0
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
awk '/^```c$/{f=1;next} /^```$/{f=0} f' README.md > "$tmp/ex.c"
if [ -s "$tmp/ex.c" ] && ${CC:-cc} -std=c99 -Wall -Wextra -Wpedantic -Wshadow -Wconversion \
     -Wdouble-promotion -Werror -Iinclude -c "$tmp/ex.c" -o "$tmp/ex.o"; then
  echo "ok   README example compiles"; pass=$((pass+1))
else
  echo "FAIL README example does not compile"; fail=$((fail+1))
fi
printf 'int setup(void);\nint main(void) { return setup(); }\n' > "$tmp/main.c"
if ${CC:-cc} -Iinclude "$tmp/main.c" "$tmp/ex.o" "$build/libhpfc.a" -lm -o "$tmp/ex" && "$tmp/ex"; then
  echo "ok   README example links and its setup() succeeds"; pass=$((pass+1))
else
  echo "FAIL README example does not link or setup() fails"; fail=$((fail+1))
fi
echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
