#!/bin/sh
# hpfc-ident on both plants: a 1 kg tool whose centre is 5 mm along the sensor axis,
# and a sensor bias of (0.5, -0.3, 1.2) N, (10, -20, 3) N mm, with the Nano25-class noise
# and quantisation: the six-pose identification recovers them (mass within 1%, centre
# within 0.5 mm, bias within 0.02 N and 1 N mm).
build=${BUILD:-build}
pass=0; fail=0
for plant in cvode ode; do
  out=$("$build/hpfc-ident" --plant "$plant" --set plant.tool_mass=1.0 \
        --set "sensor.bias=0.5 -0.3 1.2 0.01 -0.02 0.003" 2>&1); rc=$?
  if [ "$rc" -ne 0 ]; then echo "FAIL $plant: exit $rc: $out"; fail=$((fail+1)); continue; fi
  res=$(printf '%s' "$out" | tr -d '{}"' | sed 's/\[//g; s/\]//g' | tr ',' '\n' | awk -F: '
      $1 == "mass" { m = $2 } $1 == "com" { i = 1; com[i] = $2; mode = "com"; next }
      $1 == "bias" { i = 1; b[i] = $2; mode = "bias"; next }
      NF == 1 && mode == "com" { com[++i] = $1; if (i == 3) mode = "" ; next }
      NF == 1 && mode == "bias" { b[++i] = $1; if (i == 6) mode = ""; next }
      END {
        ok = (m > 0.99 && m < 1.01) && (com[3] > 0.0045 && com[3] < 0.0055) &&
             (com[1] < 5e-4 && com[1] > -5e-4) && (com[2] < 5e-4 && com[2] > -5e-4)
        want[1] = 0.5; want[2] = -0.3; want[3] = 1.2; want[4] = 0.01; want[5] = -0.02; want[6] = 0.003
        for (k = 1; k <= 6; k++) { d = b[k] - want[k]; if (d < 0) d = -d; if (d > (k <= 3 ? 0.02 : 0.001)) ok = 0 }
        printf "%s mass %.5f com %.5f %.5f %.5f\n", ok ? "ok" : "bad", m, com[1], com[2], com[3] }')
  case "$res" in
    ok*) echo "ok   $plant: ${res#ok }"; pass=$((pass+1)) ;;
    *) echo "FAIL $plant: $res from $out"; fail=$((fail+1)) ;;
  esac
done
echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
