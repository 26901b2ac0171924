#!/bin/sh
# No file tracked by git may refer to a path outside the repository: someone who clones
# it has nothing else. Every tracked text file (git ls-files; binary files skipped) is
# searched for three kinds of reference (docs/static-analysis.md, "Outside references"):
#
# (a) names of documents that were never part of the repository: the project's former
#     input documents (a method restatement, a protocol digest, an arm-model table, a
#     code-models note, a raw text extraction of the paper) and the folders they lived in
#     next to the checkouts. The patterns are assembled from pieces below, so this file
#     does not contain the names it forbids.
# (b) a relative path that climbs above the repository root: a run of leading "../"
#     components (after a blank, a quote, ( = : , ; < > { [ or the start of a line) longer
#     than the file's depth. docs/a.md may go up one level, tests/tools/b.c two. Makefiles
#     (Makefile, *.mk) and scripts (a first line starting with #!) run from the root, so
#     in them any leading "../" climbs out. A "../" inside a path ($(dirname "$0")/..) is
#     relative to that path, not to the file, and is not checked.
# (c) an absolute path of a developer machine. A token is an absolute path when a "/" and
#     a letter follow a blank, a quote, = ( [ { < > , ; : ! - or -I/-L, or the start of a
#     line (so "http://host/x", "N/s", "$(BUILD)/x", "$d"/x are not). Its first component
#     decides:
#       usr bin sbin lib lib32 lib64 libx32 etc dev proc sys run: system paths a program
#         legitimately uses (/usr/bin/python3, /dev/null, /proc/net/udp), allowed;
#       nonexistent, path: the conventional path that exists nowhere and the
#         conventional placeholder (/path/to/hpfc), allowed;
#       tmp: allowed alone (TMPDIR's default) or as a mktemp template (a component with
#         XXXXXX); any other path below it is a machine's (a CI directory), forbidden;
#       home root work Users mnt media srv scratch Volumes private: forbidden, with or
#         without more components;
#       anything else: forbidden with a second component (an author's own tree), allowed
#         as a single one (a .gitignore anchor, an awk /regex/, a unit are no paths).
#     file:// URLs and Windows user folders (C:\Users\...) are forbidden too. A root
#     legitimately needed later joins the allowed list with its reason.
#
# The matcher is first run on planted files, each with one forbidden form, and on a file
# of legitimate paths: a pattern that no longer matches fails here instead of passing
# the repository. Outside a git checkout (a release tarball) there is no list of tracked
# files: the repository scan prints a skip line and counts neither as passed nor failed.
# Only this file's own path is left out of the scan (its comments describe the forms).
pass=0; fail=0
root=$(cd "$(dirname "$0")/../.." && pwd) || exit 1
self=tests/tools/test_no_outside_refs.sh
tmp=$(mktemp -d "${TMPDIR:-/tmp}/outside_refs.XXXXXX") || exit 1
trap 'rm -rf "$tmp"' EXIT

# (a): the forbidden names, from pieces.
n1="ALGO""RITHM"; n2="PROTO""COLS"; n3="ROB""OTS"; n4="CODE""-MODELS"
n5="paper""-text-extraction"; n6="sha""red"
re_a="(^|[^A-Za-z0-9_])(${n1}([^A-Za-z0-9_]|\$)|${n2}\\.md|${n3}\\.md|${n4}|${n5}"
re_a="${re_a}|\\.\\./${n6}([^A-Za-z0-9_]|\$)|${n6}/(spec|reference)/)"
# (b) and (c): the token patterns; the awk filters below apply the rules.
bnd="[[:space:]\"'\`=(,;:<>{[]"
re_b="(^|${bnd})(\\.\\./)+"
pc="[A-Za-z0-9._+@%~-]"
re_c="(^|[[:space:]'\`=(,;:!<>{[-]|-[IL])\"?/[A-Za-z]${pc}*(/${pc}+)*"
re_u="file://|[A-Za-z]:[\\\\/]+(Users|Documents and Settings)[\\\\/]"

# scan LIST: LIST holds NUL-separated paths relative to the current directory; prints one
# line per finding, "path:line: rule: text".
scan() {
  xargs -0 -r grep -I -n -s -o -E -e "$re_a" -- < "$1" |
    sed 's/^\([^:]*:[0-9]*:\)\(.*\)$/\1 (a) name of an outside document: \2/'
  xargs -0 -r grep -I -n -s -o -E -e "$re_u" -- < "$1" |
    sed 's/^\([^:]*:[0-9]*:\)\(.*\)$/\1 (c) local URL or user folder: \2/'
  xargs -0 -r grep -I -n -s -o -E -e "$re_b" -- < "$1" | awk '
    {
      f = $0; sub(/:.*/, "", f); r = substr($0, length(f) + 2)
      ln = r; sub(/:.*/, "", ln); m = substr(r, length(ln) + 2)
      if (!(f in lim)) {
        d = gsub(/\//, "/", f); first = ""
        if ((getline first < f) > 0 && first ~ /^#!/) d = 0
        close(f)
        if (f ~ /(^|\/)Makefile$/ || f ~ /\.mk$/) d = 0
        lim[f] = d
      }
      up = gsub(/\.\.\//, "../", m)
      if (up > lim[f])
        printf "%s:%s: (b) climbs %d level(s) from depth %d: %s\n", f, ln, up, lim[f], m
    }'
  xargs -0 -r grep -I -n -s -o -E -e "$re_c" -- < "$1" | awk '
    BEGIN {
      split("usr bin sbin lib lib32 lib64 libx32 etc dev proc sys run nonexistent path", a,
            " ")
      for (i in a) sys[a[i]] = 1
      split("home root work Users mnt media srv scratch Volumes private", a, " ")
      for (i in a) dev[a[i]] = 1
    }
    {
      f = $0; sub(/:.*/, "", f); r = substr($0, length(f) + 2)
      ln = r; sub(/:.*/, "", ln); m = substr(r, length(ln) + 2)
      p = substr(m, index(m, "/"))
      n = split(p, c, "/"); k = 0
      for (i = 2; i <= n; ++i) if (c[i] != "") ++k
      top = c[2]; bad = 0
      if (top in sys) bad = 0
      else if (top == "tmp") bad = k > 1 && p !~ /XXXXXX/
      else if (top in dev) bad = 1
      else bad = k > 1
      if (bad) printf "%s:%s: (c) absolute path of a machine: %s\n", f, ln, p
    }'
}

# Self-test: each planted file holds one forbidden form and must give a finding.
mkdir -p "$tmp/p/docs" "$tmp/p/tests/tools" "$tmp/p/src" "$tmp/ok/docs" \
  "$tmp/ok/tests/unit"
i=0
plant() { # plant PATH TEXT: a file of the planted tree
  i=$((i + 1)); printf '%s\n' "$2" > "$tmp/p/$1"
}
plant "docs/a1.md" "see ${n1}.md section 3"
plant "src/a2.c" "/* the second-order options (${n1} 3.3) */"
plant "docs/a3.md" "the wire facts of ${n2}.md"
plant "docs/a4.md" "numbers as in ${n3}.md"
plant "docs/a5.md" "habits of ${n4}.md"
plant "docs/a6.md" "read reference/${n5}.txt"
plant "docs/a7.md" "the spec in ../${n6}/spec/x.md"
plant "docs/a8.md" "under ${n6}/reference/ next to the checkout"
plant "docs/b1.md" "see [x](../../x/y.md)"
plant "Makefile" "include ../common.mk"
plant "tests/tools/b3.sh" "#!/bin/sh
cat ../x/data.csv"
plant "tests/tools/b4.c" "#include \"../../../x.h\""
plant "docs/c1.md" "built in /home/alice/src/hpfc"
plant "docs/c2.md" "the checkout at /work/wt-method"
plant "docs/c3.md" "cache in /root/.cache/x"
plant "docs/c4.md" "results in /tmp/ci/run-17"
plant "docs/c5.md" "cc -I/home/bob/include x.c"
plant "src/c6.c" "const char *p = \"/Users/bob/x\";"
plant "docs/c7.md" "PATH=/usr/bin:/srv/tools/bin"
plant "docs/c8.md" "out=\${OUT:-/mnt/data/out}"
plant "docs/c9.md" "cd /abs/out/0003"
plant "docs/c10.md" "open file:///usr/share/doc/x"
plant "docs/c11.md" "C:\\Users\\bob\\hpfc"
plant "docs/c12.md" "the home directory /home"
(cd "$tmp/p" && find . -type f | sed 's|^\./||' | tr '\n' '\0' > "$tmp/plist")
(cd "$tmp/p" && scan "$tmp/plist") > "$tmp/pfound"
missed=""
for f in $(cd "$tmp/p" && find . -type f | sed 's|^\./||'); do
  grep -q "^$f:" "$tmp/pfound" || missed="$missed $f"
done
if [ -z "$missed" ]; then
  echo "ok   self-test: all $i planted outside references found"; pass=$((pass + 1))
else
  echo "FAIL self-test: planted references not found in:$missed"; fail=$((fail + 1))
fi

# ... and legitimate paths must give none.
cat > "$tmp/ok/tests/unit/legit.sh" <<'EOF'
#!/usr/bin/env bash
py=/usr/bin/python3; "$py" -c 1 >/dev/null 2>/dev/full < /dev/null
grep -q x /proc/net/udp /proc/cpuinfo /sys/devices/system/clocksource/x
t=$(mktemp -d "${TMPDIR:-/tmp}/x.XXXXXX"); cp a "$t"/local/00/x; ls "/tmp"
q=/tmp/hpfc-fuzz.XXXXXX; r=/nonexistent/dir/x.params; cd "$(dirname "$0")/.."
https://github.com/RethinkRobotics/sawyer_robot and http://www.ros.org/wiki/xacro
EOF
cat > "$tmp/ok/docs/legit.md" <<'EOF'
See ../README.md and [the port](../port/port.h); speeds in m/s, |v|/a_max, 1/s,
`$(BUILD)/obj/x`, outdir."/force.png", a single /tidy/ or /build/ name, ref_rx..ref_rz,
J = [0 I; 0 -I/tau], $OUT/tidy/*.rc, -L /usr/aarch64-linux-gnu, PREFIX ?= /usr/local.
EOF
printf '/build/\n/config.mak\n' > "$tmp/ok/.gitignore"
(cd "$tmp/ok" && find . -type f | sed 's|^\./||' | tr '\n' '\0' > "$tmp/olist")
(cd "$tmp/ok" && scan "$tmp/olist") > "$tmp/ofound"
if [ ! -s "$tmp/ofound" ]; then
  echo "ok   self-test: legitimate system, temporary and relative paths not flagged"
  pass=$((pass + 1))
else
  echo "FAIL self-test: legitimate paths flagged:"; sed 's/^/     /' "$tmp/ofound"
  fail=$((fail + 1))
fi

# The repository, when it is a git checkout of its own: a tarball unpacked inside some
# other checkout must not pass on an empty list.
top=""
command -v git >/dev/null 2>&1 &&
  top=$(git -C "$root" rev-parse --show-toplevel 2>/dev/null)
if [ -n "$top" ] && [ "$top" = "$(cd "$root" && pwd -P)" ]; then
  (cd "$root" && git ls-files -z -- . ":(exclude)$self") > "$tmp/list"
  nfiles=$(tr -cd '\0' < "$tmp/list" | wc -c | tr -d ' ')
  (cd "$root" && scan "$tmp/list") > "$tmp/found"
  if [ "$nfiles" -eq 0 ]; then
    echo "skip repository scan: git tracks no files here yet"
  elif [ ! -s "$tmp/found" ]; then
    echo "ok   no tracked file refers to a path outside the repository ($nfiles files)"
    pass=$((pass + 1))
  else
    echo "FAIL tracked files refer to paths outside the repository:"
    sed 's/^/     /' "$tmp/found"
    fail=$((fail + 1))
  fi
else
  echo "skip repository scan: not a git checkout (no list of tracked files)"
fi
echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
