# Worst-case stack depth from a root function over gcc -fcallgraph-info=su output
# (*.ci files, VCG syntax). Prints the depth, the path, and the external calls whose
# frames gcc cannot see (libm, memset), which get a stated allowance each.
# Usage: awk -f stack_depth.awk -v root=hpfc_step [-v ext_allow=256] build/obj/src/*.ci
function field(s, key,   i, r) {
    i = index(s, key "\"")
    if (i == 0) return ""
    r = substr(s, i + length(key) + 1)
    return substr(r, 1, index(r, "\"") - 1)
}
/^node:/ {
    t = field($0, "title: ")
    lab = field($0, "label: ")
    if (match(lab, /[0-9]+ bytes \([a-z,]+\)/)) {
        m = substr(lab, RSTART, RLENGTH)
        split(m, parts, " ")
        b = parts[1] + 0
        if (m ~ /dynamic/ && m !~ /bounded/) dyn[t] = 1
        if (!(t in frame) || b > frame[t]) frame[t] = b
    } else if (!(t in frame)) {
        ext[t] = 1
    }
}
/^edge:/ {
    s = field($0, "sourcename: "); d = field($0, "targetname: ")
    key = s SUBSEP d
    if (!(key in seen)) { seen[key] = 1; nout[s]++; out[s, nout[s]] = d }
}
function depth(f,   i, d, best, bp) {
    if (f in memo) return memo[f]
    if (onstack[f]) { recursion = recursion " " f; return 0 }
    if (f in dyn) dynamic = dynamic " " f
    onstack[f] = 1
    best = 0; bp = ""
    for (i = 1; i <= nout[f]; i++) {
        d = depth(out[f, i])
        if (d > best) { best = d; bp = out[f, i] }
    }
    onstack[f] = 0
    if (f in frame) own = frame[f]
    else { own = ext_allow; extcalls[f] = 1 }
    memo[f] = own + best
    next_on_path[f] = bp
    return memo[f]
}
END {
    if (ext_allow == "") ext_allow = 256
    if (!(root in frame)) { print "root " root " not found (unbounded)"; exit 1 }
    total = depth(root)
    path = root; f = root
    while (next_on_path[f] != "") { f = next_on_path[f]; path = path " > " f "(" (f in frame ? frame[f] : ext_allow) ")" }
    e = ""
    for (x in extcalls) e = e " " x
    msg = "hpfc_step worst stack " total " bytes; path " path "; external calls counted at " ext_allow " bytes each:" e
    if (recursion != "") msg = msg "; recursion at" recursion
    if (dynamic != "") msg = msg "; dynamic frames in" dynamic
    print msg
}
