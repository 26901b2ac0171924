#!/bin/sh
# What the host programs print (issue 12, defects 3 and 9): hpfc-sim's, hpfc-tune's and
# hpfc-ident's JSON parses as strict JSON (RFC 8259: no NaN or Infinity) whatever the
# values - a metric that overflows, a run name with quotes, backslashes, control
# characters and bytes that are not UTF-8 - with non-finite numbers as null; and every
# program (hpfc-sim, its --log, hpfc-tune, hpfc-ident, hpfc-replay, hpfc-toy-demo) whose
# output cannot be written (/dev/full) says so and exits non-zero instead of 0.
# hpfc-run's share is in test_two_process.sh (it needs a plant to talk to).
build=${BUILD:-build}
pass=0; fail=0
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
py=/usr/bin/python3
ok() { echo "ok   $1"; pass=$((pass+1)); }
no() { echo "FAIL $1"; fail=$((fail+1)); }

# jget FILE KEY: the value of a top-level key of the strict JSON in FILE (null: None),
# or exit 1 when FILE is not one strict JSON object.
jget() {
  "$py" -c '
import json, sys
def no_constant(c):
    raise ValueError("not JSON: " + c)
with open(sys.argv[1], "rb") as f:
    d = json.loads(f.read().decode("utf-8"), parse_constant=no_constant)
v = d[sys.argv[2]]
sys.stdout.write(repr(v) if not isinstance(v, str) else v)
' "$1" "$2" 2>"$tmp/py.err"
}

# full NAME WANT_RC PROG ARGS...: stdout to /dev/full: exit WANT_RC and "write error".
full() {
  name=$1; want=$2; shift 2
  "$@" > /dev/full 2> "$tmp/full.err"; rc=$?
  if [ "$rc" = "$want" ] && grep -q "standard output: write error" "$tmp/full.err"; then ok "$name: exit $rc, $(grep -m1 'write error' "$tmp/full.err")"
  else no "$name: exit $rc (want $want and a write error): $(head -c 300 "$tmp/full.err")"; fi
}

S="$build/hpfc-sim --quiet --duration 0.5"

# --- hpfc-sim's JSON
$S --set controller.Fz_ref=1e308 > "$tmp/big.json" 2>/dev/null
v=$(jget "$tmp/big.json" CCF)
[ "$v" = None ] && ok "Fz_ref = 1e308: strict JSON, the infinite CCF is null" || no "Fz_ref = 1e308: CCF '$v' ($(tail -1 "$tmp/py.err"))"
name=$(printf 'q"uote b\\ack\ttab\001ctl')
$S --set "run.name=$name" > "$tmp/name.json" 2>/dev/null
v=$(jget "$tmp/name.json" scenario)
[ "$v" = "$name" ] && ok "run.name with a quote, a backslash, a tab and a control character: the same name back" || no "odd run.name: got '$v' ($(tail -1 "$tmp/py.err"))"
printf '[run]\nname = caf\303\251 \377 end\n' > "$tmp/utf8.ini"
$S "$tmp/utf8.ini" > "$tmp/utf8.json" 2>/dev/null
v=$(jget "$tmp/utf8.json" scenario)
[ "$v" = "$(printf 'caf\303\251 \357\277\275 end')" ] && ok "run.name: UTF-8 kept, a stray byte becomes U+FFFD" || no "run.name bytes: got '$v' ($(tail -1 "$tmp/py.err"))"

# --- write errors
full "hpfc-sim > /dev/full" 2 $S
$S --log /dev/full > "$tmp/log.json" 2> "$tmp/log.err"; rc=$?
[ "$rc" = 2 ] && grep -q "/dev/full: write error" "$tmp/log.err" && ok "hpfc-sim --log /dev/full: exit 2, $(cat "$tmp/log.err")" || no "--log /dev/full: exit $rc: $(cat "$tmp/log.err")"
$S --log "$tmp/a.csv" > /dev/null 2>&1
full "hpfc-tune > /dev/full" 2 "$build/hpfc-tune" "$tmp/a.csv"
cp "$tmp/a.csv" "$tmp/q\"uote.csv"
"$build/hpfc-tune" "$tmp/q\"uote.csv" > "$tmp/tune.json" 2>/dev/null
v=$(jget "$tmp/tune.json" log)
[ "$v" = "$tmp/q\"uote.csv" ] && ok "hpfc-tune: a log name with a quote, strict JSON" || no "hpfc-tune log name: '$v' ($(tail -1 "$tmp/py.err"))"
"$build/hpfc-ident" --quiet > "$tmp/ident.json" 2>/dev/null
v=$(jget "$tmp/ident.json" true_tool_mass)
[ -n "$v" ] && [ "$v" != None ] && ok "hpfc-ident: strict JSON (true_tool_mass $v)" || no "hpfc-ident JSON: $(tail -1 "$tmp/py.err")"
full "hpfc-ident > /dev/full" 2 "$build/hpfc-ident" --quiet
full "hpfc-replay > /dev/full" 2 "$build/hpfc-replay" tests/data/replay_small.csv
grep -q "stopped: the output could not be written" "$tmp/full.err" && ! grep -q "input error" "$tmp/full.err" \
  && ok "hpfc-replay: the summary blames the output, not the input" || no "hpfc-replay summary: $(cat "$tmp/full.err")"
"$build/hpfc-replay" tests/data/replay_small.csv -o /dev/full > /dev/null 2> "$tmp/o.err"; rc=$?
[ "$rc" = 2 ] && grep -q "/dev/full: write error" "$tmp/o.err" && ok "hpfc-replay -o /dev/full: exit 2" || no "hpfc-replay -o /dev/full: exit $rc: $(cat "$tmp/o.err")"
full "hpfc-toy-demo > /dev/full" 2 "$build/hpfc-toy-demo"

echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
