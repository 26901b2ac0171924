# Sourced by the loopback tests: free_udp_base COUNT prints a port B such that no UDP
# socket on this machine is bound to B .. B+COUNT-1 right now, drawn at random from
# 20000-59999, so that two test runs side by side (two CI jobs on one host) do not take
# the same ports. Reads /proc/net/udp{,6}; prints nothing and fails after 64 tries.
# free_tcp_base COUNT does the same for TCP (/proc/net/tcp{,6}: listening or connected).
free_udp_base() {
  _free_port_base "$1" /proc/net/udp /proc/net/udp6
}
free_tcp_base() {
  _free_port_base "$1" /proc/net/tcp /proc/net/tcp6
}
_free_port_base() {
  _n=$1 _try=0; shift
  _used=$(awk 'FNR > 1 { split($2, a, ":"); h = toupper(a[2]); v = 0
                 for (i = 1; i <= length(h); i++) v = v * 16 + index("0123456789ABCDEF", substr(h, i, 1)) - 1
                 print v }' "$@" 2>/dev/null)
  while [ "$_try" -lt 64 ]; do
    _r=$(od -An -tu2 -N2 /dev/urandom | tr -d ' ')
    _b=$((20000 + _r % (40000 - _n)))
    if ! printf '%s\n' "$_used" | awk -v b="$_b" -v n="$_n" '$1 >= b && $1 < b + n { f = 1 } END { exit !f }'; then
      echo "$_b"
      return 0
    fi
    _try=$((_try + 1))
  done
  return 1
}
