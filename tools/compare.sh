#!/bin/sh
# make compare: all ten commutation combinations on E1, on both plants, as a Markdown
# table in the layout of the paper's Table 3, the paper's rows beside ours: with the
# paper's gains (Table 2), and with the level-2 gains hpfc-tune proposes from a log of
# this loop (docs/tracking.md).
# Usage: tools/compare.sh BUILD_DIR [OUT.md] [extra hpfc-sim args...]
set -eu
build=${1:-build}
out=${2:-results/compare.md}
shift 2 2>/dev/null || shift $#
mkdir -p "$(dirname "$out")"
scen=sim/scenarios/e1_circle_obstacle.ini
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# The paper's Table 3 (real Sawyer): eq in TEC MCA CCA CCF E_in_xy E_eq_z E_eq_ab ERT
paper() {
  case "$1 $2" in
    "sign pos") echo "1531 0.499 0.0349 10.54 1.57 3.18 92.5 1.301" ;;
    "sign tanhp") echo "1474 0.494 0.0336 10.13 2.38 3.65 87.1 1.470" ;;
    "tanh pos") echo "794 0.185 0.0213 7.91 1.48 2.65 73.7 1.279" ;;
    "tanh tanhp") echo "564 0.064 0.0184 7.12 1.26 2.39 70.5 1.239" ;;
    "quasi-continuous pos") echo "1178 0.489 0.0297 9.57 1.97 4.89 88.9 1.233" ;;
    "quasi-continuous tanhp") echo "1026 0.365 0.0293 9.05 1.92 4.63 72.5 1.248" ;;
    "twisting pos") echo "902 0.303 0.0235 8.57 1.76 2.83 81.8 1.218" ;;
    "twisting tanhp") echo "762 0.446 0.0237 8.25 1.21 2.56 82.3 1.293" ;;
    "super-twisting pos") echo "919 0.232 0.0235 8.58 1.81 4.59 60.7 1.294" ;;
    "super-twisting tanhp") echo "693 0.130 0.0221 9.54 1.17 4.38 52.6 1.205" ;;
  esac
}
# The level-2 gains for this loop: hpfc-tune fits the drives' lag from a 20 s log of E1
# and proposes K_Tv, K_Tp and bias_accel (docs/tracking.md, "What hpfc-tune proposes").
"$build/hpfc-sim" "$scen" --plant cvode --duration 20 --quiet --log "$tmp/tune.csv" > /dev/null
"$build/hpfc-tune" --drive "$tmp/tune.csv" > "$tmp/tune.json" 2> /dev/null || true
jkey() { tr ',' '\n' < "$tmp/tune.json" | sed -n "s/^\"$1\":\(.*\)/\1/p" | head -1; }
kv=$(jkey K_Tv); kp=$(jkey K_Tp); ba=$(jkey bias_accel)
case "$kv$kp$ba" in
  *[!0-9.e+-]*|"") echo "compare.sh: hpfc-tune proposed no level-2 gains: $(cat "$tmp/tune.json")" >&2; exit 1 ;;
esac
val() { # key json
  printf '%s' "$2" | tr ',' '\n' | sed -n "s/^\"$1\":\"\{0,1\}\([^\"]*\)\"\{0,1\}\$/\1/p" | head -1
}
{
  echo "# E1 comparison: ten commutation combinations"
  echo
  echo "Scenario \`$scen\`; each row: the paper's real-robot figures (Table 3), then ours on"
  echo "the ODE and the CVODE plant. Units: TEC (rad/s^2)^2 s, MCA rad/s^2, CCA rad/s^2,"
  echo "CCF as phi, E_in_xy N, E_eq_z N, E_eq_ab N mm, ERT mm; max_Fxy N."
  echo
  echo "Rows \"ode\" and \"cvode\" run the paper's gains (Table 2, K_Tv 5, K_Tp 3); rows"
  echo "\"ode, tuned\" and \"cvode, tuned\" the level-2 gains hpfc-tune proposes from a"
  echo "log of this loop, K_Tv $kv, K_Tp $kp, bias_accel $ba (docs/tracking.md)."
  echo
  echo "| equalities | inequality | source | TEC | MCA | CCA | CCF | E_in,xy | E_eq,z | E_eq,ab | ERT | max Fxy | status |"
  echo "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"
  for eq in sign tanh quasi-continuous twisting super-twisting; do
    for in in pos tanhp; do
      set -- $(paper "$eq" "$in")
      echo "| $eq | $in | paper | $1 | $2 | $3 | $4 | $5 | $6 | $7 | $8 | | |"
      for run in ode cvode "ode, tuned" "cvode, tuned"; do
        plant=${run%%,*}
        if [ "$plant" = "$run" ]; then
          j=$("$build/hpfc-sim" "$scen" --plant "$plant" --eq "$eq" --in "$in" --quiet 2>"$tmp/err") || true
        else
          j=$("$build/hpfc-sim" "$scen" --plant "$plant" --eq "$eq" --in "$in" --quiet \
            --set controller.K_Tv="$kv" --set controller.K_Tp="$kp" --set controller.bias_accel="$ba" \
            2>"$tmp/err") || true
        fi
        if [ -z "$j" ]; then
          echo "| $eq | $in | $run | failed: $(head -c 80 "$tmp/err") | | | | | | | | | |"
          continue
        fi
        printf '| %s | %s | %s | %.4g | %.4g | %.4g | %.4g | %.3g | %.3g | %.3g | %.3g | %.3g | %s |\n' \
          "$eq" "$in" "$run" "$(val TEC "$j")" "$(val MCA "$j")" "$(val CCA "$j")" "$(val CCF "$j")" \
          "$(val E_in_xy "$j")" "$(val E_eq_z "$j")" "$(val E_eq_ab "$j")" "$(val ERT "$j")" \
          "$(val max_F_xy "$j")" "$(val status "$j")"
      done
    done
  done
} > "$out"
cat "$out"
echo
echo "written to $out"
