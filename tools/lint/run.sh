#!/bin/sh
# Static analysis of the core (src/) and the port layer (port/): cppcheck, then
# clang-tidy per file in parallel. Usage: tools/lint/run.sh OUTDIR (from the repository
# root; `make lint` passes $(BUILD)/lint and the compile flags). Exits 1 on any finding,
# on a stale suppression and when a tool cannot run. docs/static-analysis.md.
set -u

OUT=${1:-build/lint}
CPPCHECK=${CPPCHECK:-cppcheck}
CLANG_TIDY=${CLANG_TIDY:-clang-tidy}
LINT_JOBS=${LINT_JOBS:-2}
WARN_FLAGS="-std=c99 -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wdouble-promotion"
LINT_CORE_FLAGS=${LINT_CORE_FLAGS:-$WARN_FLAGS -Iinclude}
LINT_PORT_FLAGS=${LINT_PORT_FLAGS:-$WARN_FLAGS -Iinclude -Iport -Ihost -D_POSIX_C_SOURCE=200809L}
CPPCHECK_SUPP=tools/lint/cppcheck-suppressions.txt
TIDY_SUPP=tools/lint/clang-tidy-suppressions.txt

for t in "$CPPCHECK" "$CLANG_TIDY"; do
    command -v "$t" >/dev/null 2>&1 || { echo "lint: $t not found" >&2; exit 2; }
done
rm -rf "$OUT"
mkdir -p "$OUT/tidy"
CORE_SRC=$(ls src/*.c)
# With the port: host/port_fault.c, the port contract's fault-injecting wrapper (a port),
# host/urdf.c, the parser of the arm files users bring (outside input, as the port's),
# host/urdf_write.c, the writer of the files other URDF tools read, the sensor's
# calibration page: its HTTP reader, page reader, fetch and server (network input), and
# host/shape_file.c with host/shape.c, the readers of the part shapes' files and the
# geometry on their data, and host/input_file.c with host/err_msg.c, which open the
# files those read and word their refusals.
# port/*.pb.c is nanopb's generated code (docs/egm.md), not checked; the codec that
# uses it (port/egm.c) is
PORT_SRC="$(ls port/*.c | grep -v '\.pb\.c$') host/port_fault.c host/urdf.c host/urdf_write.c host/http_msg.c \
host/netft_page.c host/netft_fetch.c host/netft_httpd.c host/shape_file.c host/shape.c host/input_file.c host/err_msg.c"
start=$(date +%s)

# --- cppcheck: the core as the core is built (no POSIX), then the port -------------
# --enable=information reports suppressions that no longer match anything.
run_cppcheck() {
    "$CPPCHECK" --std=c99 --enable=warning,style,performance,portability,information \
        --inconclusive --quiet --suppressions-list="$CPPCHECK_SUPP" \
        --template='{file}:{line}:{column}: {severity}: {message} [{id}]' "$@"
}
# shellcheck disable=SC2086 # the file lists are split on purpose
run_cppcheck -Iinclude $CORE_SRC 2>"$OUT/cppcheck.txt"
rc_core=$?
# shellcheck disable=SC2086
# nanopb's <pb.h> is a system header, not parsed; the generated egm.pb.h checks its
# version macro with #error, so it is given here as pb.h defines it
run_cppcheck --library=posix -Iinclude -Iport -Ihost -D_POSIX_C_SOURCE=200809L -DPB_PROTO_HEADER_VERSION=40 $PORT_SRC \
    2>>"$OUT/cppcheck.txt"
rc_port=$?
cpp_n=$(grep -c ': [a-z]*: .*\[[A-Za-z0-9_]*\]$' "$OUT/cppcheck.txt")
if [ "$rc_core" -ne 0 ] || [ "$rc_port" -ne 0 ]; then
    [ "$cpp_n" -gt 0 ] || cpp_n=1 # the tool itself failed
fi
cat "$OUT/cppcheck.txt"

# --- clang-tidy: .clang-tidy at the root; core and port get their own build flags ----
export CLANG_TIDY LINT_CORE_FLAGS LINT_PORT_FLAGS OUT
# shellcheck disable=SC2016,SC2086 # the inner shell expands; the lists are split
printf '%s\n' $CORE_SRC $PORT_SRC | xargs -P "$LINT_JOBS" -n 1 sh -c '
    f=$1
    case $f in port/*|host/*) flags=$LINT_PORT_FLAGS ;; *) flags=$LINT_CORE_FLAGS ;; esac
    o=$OUT/tidy/$(printf "%s" "$f" | tr / _)
    "$CLANG_TIDY" --quiet "$f" -- $flags >"$o.txt" 2>"$o.err"
    echo $? >"$o.rc"' sh

# A file whose run failed without a single diagnostic: the tool could not run on it.
tidy_fail=0
for rcf in "$OUT"/tidy/*.rc; do
    base=${rcf%.rc}
    if [ "$(cat "$rcf")" -ne 0 ] && ! grep -q ': \(warning\|error\): ' "$base.txt"; then
        echo "lint: clang-tidy failed on $(basename "$base"):" >&2
        cat "$base.err" >&2
        tidy_fail=$((tidy_fail + 1))
    fi
done

# Diagnostics, each with its notes, without the headers' repeats from several
# translation units; the suppression list removes the accepted ones and each of its
# entries must still match something.
cat "$OUT"/tidy/*.txt | awk -v root="$(pwd)/" -v supp="$TIDY_SUPP" -v out="$OUT" '
    BEGIN {
        while ((getline line < supp) > 0) {
            sub(/#.*/, "", line)
            if (split(line, w, " ") >= 2) { ns++; sfile[ns] = w[1]; scheck[ns] = w[2]; used[ns] = 0 }
        }
    }
    function flush() {
        if (key == "" || (key in seen)) { key = ""; return }
        seen[key] = 1
        for (i = 1; i <= ns; ++i)
            if (kfile == sfile[i] && index("," kchecks ",", "," scheck[i] ",")) { used[i] = 1; nsupp++; key = ""; return }
        nfind++
        printf "%s", block
        key = ""
    }
    {
        if (index($0, root) == 1) $0 = substr($0, length(root) + 1)
        if ($0 ~ /^[^ :]+:[0-9]+:[0-9]+: (warning|error): .*\]$/) {
            flush()
            key = $0
            kfile = $0; sub(/:.*/, "", kfile)
            kchecks = $0; sub(/.*\[/, "", kchecks); sub(/\]$/, "", kchecks)
            block = $0 "\n"
        } else if (key != "") {
            block = block $0 "\n"
        }
    }
    END {
        flush()
        for (i = 1; i <= ns; ++i)
            if (!used[i]) { printf "%s: stale entry in %s: %s %s\n", "lint", supp, sfile[i], scheck[i]; nfind++ }
        printf "%d %d\n", nfind, nsupp > (out "/tidy.count")
    }'
read -r tidy_n tidy_supp <"$OUT/tidy.count"
tidy_n=$((tidy_n + tidy_fail))

end=$(date +%s)
# shellcheck disable=SC2086
nfiles=$(printf '%s\n' $CORE_SRC $PORT_SRC | wc -l)
echo "lint: $nfiles files, $((end - start)) s"
echo "lint: cppcheck   $cpp_n finding(s)"
echo "lint: clang-tidy $tidy_n finding(s) ($tidy_supp suppressed by $TIDY_SUPP)"
[ "$cpp_n" -eq 0 ] && [ "$tidy_n" -eq 0 ]
