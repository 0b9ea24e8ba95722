#!/usr/bin/env bash
# The long fuzz run (docs/reliability.md, "Fuzzing"): every target at nice 19 until it has run
# RUNS inputs (default 10 million) or SECONDS have passed, all targets at once, each growing its
# own corpus in OUT/corpus/<target> from fuzz/corpus/<target>.
#
#   scripts/fuzz_long.sh [-n RUNS] [-t SECONDS] [-T TIMEOUT] [-o OUT] [-b BUILD] [TARGET...]
#   scripts/fuzz_long.sh --merge [-o OUT] [-b BUILD] [TARGET...]
#
# TARGET: obj mtl scene manifest (default: all). BUILD: the fuzz build (default build-fuzz, made
# with `scripts/fuzz.sh build`). OUT: default BUILD/long. Logs go to OUT/logs/<target>.log,
# findings (the inputs) to OUT/findings/<target>-*. At the end it prints, per target, the
# executions, exec/s, coverage (edges, features) and corpus size libFuzzer reports, and whether
# it found anything; exit 1 if any did. TIMEOUT (default 25): the wall-clock seconds one input may
# take before it counts as a hang (raise it on a machine so loaded that nice 19 gets little CPU).
# --merge minimises fuzz/corpus/<target> together with OUT/corpus/<target> (libFuzzer -merge=1:
# the smallest set of inputs with the same coverage) and replaces fuzz/corpus/<target> with it.
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
RUNS=10000000
SECONDS_MAX=0
TIMEOUT=25
BUILD="$ROOT/build-fuzz"
OUT=""
MERGE=0
TARGETS=()
while [ $# -gt 0 ]; do
    case "$1" in
        -n) RUNS="$2"; shift 2 ;;
        -t) SECONDS_MAX="$2"; shift 2 ;;
        -T) TIMEOUT="$2"; shift 2 ;;
        -o) OUT="$2"; shift 2 ;;
        -b) BUILD="$2"; shift 2 ;;
        --merge) MERGE=1; shift ;;
        -h | --help) sed -n '2,/^set -e/p' "$0" | grep '^#'; exit 0 ;;
        *) TARGETS+=("$1"); shift ;;
    esac
done
[ ${#TARGETS[@]} -gt 0 ] || TARGETS=(obj mtl scene manifest)
OUT="${OUT:-$BUILD/long}"
mkdir -p "$OUT/logs" "$OUT/findings"

if [ "$MERGE" = 1 ]; then
    for t in "${TARGETS[@]}"; do
        merged="$OUT/merged-$t"
        rm -rf "$merged" && mkdir -p "$merged" "$OUT/corpus/$t"
        nice -n 19 "$BUILD/${t}_fuzzer" -merge=1 -max_len=4096 -timeout=25 "$merged" \
            "$ROOT/fuzz/corpus/$t" "$OUT/corpus/$t" > "$OUT/logs/merge-$t.log" 2>&1
        rm -rf "$ROOT/fuzz/corpus/$t" && mv "$merged" "$ROOT/fuzz/corpus/$t"
        echo "$t: $(ls "$ROOT/fuzz/corpus/$t" | wc -l) inputs, $(du -sh --apparent-size "$ROOT/fuzz/corpus/$t" | cut -f1)"
    done
    exit 0
fi

TIME=()
[ "$SECONDS_MAX" -gt 0 ] && TIME=(-max_total_time="$SECONDS_MAX")
pids=()
for t in "${TARGETS[@]}"; do
    mkdir -p "$OUT/corpus/$t"
    nice -n 19 "$BUILD/${t}_fuzzer" -runs="$RUNS" "${TIME[@]}" -timeout="$TIMEOUT" -rss_limit_mb=2048 \
        -max_len=4096 -print_final_stats=1 -dict="$ROOT/fuzz/dict/$t.dict" \
        -artifact_prefix="$OUT/findings/$t-" "$OUT/corpus/$t" "$ROOT/fuzz/corpus/$t" \
        > "$OUT/logs/$t.log" 2>&1 &
    pids+=($!)
done
status=0
for i in "${!TARGETS[@]}"; do
    t="${TARGETS[$i]}"
    if wait "${pids[$i]}"; then verdict="no finding"; else verdict="FINDING"; status=1; fi
    log="$OUT/logs/$t.log"
    runs=$(awk '/^stat::number_of_executed_units:/ {print $2}' "$log")
    rate=$(awk '/^stat::average_exec_per_sec:/ {print $2}' "$log")
    last=$(grep -E '^#[0-9]+' "$log" | tail -1 | grep -oE 'cov: [0-9]+ ft: [0-9]+ corp: [0-9]+/[0-9]+[a-zA-Z]*')
    echo "$t: ${runs:-?} executions, ${rate:-?} exec/s, $last, $verdict (log: $log)"
done
exit "$status"
