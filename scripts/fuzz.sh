#!/usr/bin/env bash
# Builds and runs the libFuzzer targets of fuzz/ (docs/reliability.md, "Fuzzing").
#
#   scripts/fuzz.sh build [DIR]          configure (clang++-15, -DCLSHADE_FUZZ=ON) and build into
#                                        DIR (default build-fuzz): obj_fuzzer, mtl_fuzzer,
#                                        scene_fuzzer, manifest_fuzzer
#   scripts/fuzz.sh run SECONDS [DIR]    each target for SECONDS, starting from fuzz/corpus/<target>
#                                        (read only: new inputs go to a scratch folder); exit 1 at
#                                        the first finding, whose input is kept in DIR/findings/
#   scripts/fuzz.sh ci DIR               build, then run 12 s a target (what ctest's Fuzz.ShortRun
#                                        runs, after the main build has built build/fuzz-build)
#   scripts/fuzz.sh repro TARGET FILE [DIR]   runs one input (a finding) through TARGET
#
# The long run is scripts/fuzz_long.sh. A finding is an abort with a "FINDING:" line (an
# exception other than InputError, a broken promise of the reader), a sanitizer report, a leak,
# a hang (-timeout) or memory past -rss_limit_mb (fuzz/fuzz_util.h).
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
TARGETS=(obj mtl scene manifest)

find_clang() {
    for c in clang++-15 clang++; do
        if command -v "$c" > /dev/null; then
            echo "$c"
            return 0
        fi
    done
    echo "scripts/fuzz.sh: clang++-15 not found (scripts/setup.sh installs clang-15)" >&2
    return 1
}

build() {
    local dir="$1" cxx launcher=()
    cxx="$(find_clang)"
    if command -v ccache > /dev/null; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi
    cmake -S "$ROOT" -B "$dir" -DCLSHADE_FUZZ=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo \
        -DCMAKE_CXX_COMPILER="$cxx" -DCMAKE_C_COMPILER="${cxx/++/}" "${launcher[@]}" > /dev/null
    cmake --build "$dir" -j"$(nproc)"
}

# Options every run shares: a hang is an input over 25 s, 2 GB of RSS is a finding.
COMMON=(-timeout=25 -rss_limit_mb=2048 -max_len=4096 -print_final_stats=1)

run() {
    local seconds="$1" dir="$2" failed=0
    local scratch
    scratch="$(mktemp -d)"
    mkdir -p "$dir/findings"
    for t in "${TARGETS[@]}"; do
        mkdir -p "$scratch/$t"
        local log="$dir/findings/$t.log"
        if "$dir/${t}_fuzzer" "${COMMON[@]}" -max_total_time="$seconds" \
            -dict="$ROOT/fuzz/dict/$t.dict" -artifact_prefix="$dir/findings/$t-" \
            "$scratch/$t" "$ROOT/fuzz/corpus/$t" > "$log" 2>&1; then
            echo "$t: $(grep -E '^#[0-9]+.*DONE' "$log" | tail -1)"
        else
            failed=1
            echo "$t: FINDING (log: $log)"
            grep -E 'FINDING|ERROR|SUMMARY|Test unit written' "$log" | head -20
        fi
    done
    rm -rf "$scratch"
    return "$failed"
}

cmd="${1:-}"
case "$cmd" in
    build) build "${2:-$ROOT/build-fuzz}" ;;
    run) run "${2:?seconds}" "${3:-$ROOT/build-fuzz}" ;;
    ci)
        build "${2:?build dir}" > "${2}.build.log" 2>&1 || {
            cat "${2}.build.log"
            exit 1
        }
        run 12 "$2"
        ;;
    repro)
        "${4:-$ROOT/build-fuzz}/${2:?target}_fuzzer" "${COMMON[@]}" "${3:?input file}"
        ;;
    *)
        sed -n '2,/^set -e/p' "$0" | grep '^#'
        exit 2
        ;;
esac
