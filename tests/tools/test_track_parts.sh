#!/bin/sh
# tools/track/track_parts.py against a hand-made log of 8 rows (Ts 1 s, period 2 s, an
# area at work-frame x >= 0.5, recovery 2 s): the start is rows 0-1, the area rows 3-4,
# the recovery rows 5-6, the rest rows 2 and 7; one free-air row and one faulted row are
# left out. The means and shares are worked by hand below, the shares add up to ERT,
# and the error along a path in +x is "behind" when the TCP trails. A log without the
# columns is refused with exit 1 and a message.
pass=0; fail=0
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
ok() { echo "ok   $1"; pass=$((pass+1)); }
no() { echo "FAIL $1"; fail=$((fail+1)); }
py=/usr/bin/python3
# columns: t mode status track_err ref_x ref_y tcp_x tcp_y ref_vx ref_vy
{
  echo "t,mode,status,track_err,ref_x,ref_y,tcp_x,tcp_y,ref_vx,ref_vy"
  echo "0,2,0,0.004,0.0,0,0.0,0,0.1,0"
  echo "1,2,0,0.002,0.1,0,0.098,0,0.1,0"
  echo "2,2,0,0.001,0.2,0,0.199,0,0.1,0"
  echo "3,2,0,0.009,0.5,0,0.49,0,0.1,0"
  echo "4,2,0,0.009,0.6,0,0.59,0,0.1,0"
  echo "5,2,0,0.006,0.3,0,0.294,0,-0.1,0"
  echo "6,2,0,0.003,0.2,0,0.203,0,-0.1,0"
  echo "7,2,0,0.002,0.1,0,0.098,0,0.1,0"
  echo "8,1,0,0.050,0.1,0,0.0,0,0.1,0"
  echo "9,2,5,0.050,0.1,0,0.0,0,0.1,0"
} > "$tmp/log.csv"
$py tools/track/track_parts.py "$tmp/log.csv" --period 2 --recovery 2 --exclude 0.5 -1 1 1 > "$tmp/o.json" 2> "$tmp/err" \
  || no "the tool failed: $(cat "$tmp/err")"
# rows used: 0 1 2 5 6 7 (6 rows, errors 4 2 1 6 3 2 mm): ERT 3; start 4 2 -> mean 3, share
# 1; recovery 6 3 -> 4.5, share 1.5; rest 1 2 -> 1.5, share 0.5. Along the path the rest's
# TCP trails by 1 mm (row 2) and 2 mm (row 7): behind 1.5 mm, lag 15 ms at 0.1 m/s.
$py - "$tmp/o.json" <<'PYEOF' && ok "hand-worked parts: ERT 3 = 1 + 1.5 + 0.5 mm, behind 1.5 mm, lag 15 ms" || no "parts: $(cat "$tmp/o.json")"
import json, sys
o = json.load(open(sys.argv[1]))
want = {"ERT": 3.0, ("start", "mean"): 3.0, ("start", "share"): 1.0, ("recovery", "mean"): 4.5,
        ("recovery", "share"): 1.5, ("rest", "mean"): 1.5, ("rest", "share"): 0.5,
        ("rest", "behind"): 1.5, ("rest", "lag_ms"): 15.0, ("rest", "across"): 0.0}
for k, v in want.items():
    got = o[k] if isinstance(k, str) else o[k[0]][k[1]]
    if abs(got - v) > 1e-9:
        sys.exit("%s: %r, want %r" % (k, got, v))
if o["rows"] != 6 or abs(o["start"]["share"] + o["recovery"]["share"] + o["rest"]["share"] - o["ERT"]) > 1e-12:
    sys.exit("rows or shares")
PYEOF
printf 't,x\n0,1\n1,2\n' > "$tmp/bad.csv"
$py tools/track/track_parts.py "$tmp/bad.csv" > /dev/null 2> "$tmp/err"; rc=$?
[ "$rc" = 1 ] && grep -q "not an hpfc-sim log" "$tmp/err" && ok "a foreign log: exit 1, $(cat "$tmp/err")" || no "foreign log: exit $rc"
echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
