#!/usr/bin/env bash
# Kernel build time of `clshade render`, cold and warm, as render itself reports it:
#   build = ClRuntime::program (clBuildProgram, or loading the cached binary),
#   shade = resolve + shade on the device, including PoCL's first-launch work-group compile.
#   wall  = the whole process.
# cold: empty PoCL cache and empty clshade program cache; warm: both filled by the cold run;
# clshade cache only: PoCL's cache emptied again, the clshade binary cache kept.
# Usage: bench/build_time.sh [build/clshade] [examples/showroom.json]
set -euo pipefail
bin=${1:-build/clshade}
scene=${2:-examples/showroom.json}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
run() {
    local t0 t1 line
    t0=$(date +%s%N)
    line=$(POCL_CACHE_DIR="$tmp/pocl" CLSHADE_CACHE_DIR="$tmp/clshade" \
           "$bin" render "$scene" -o "$tmp/out.png" --width 320 --height 180)
    t1=$(date +%s%N)
    echo "$line" | sed -n 's/.*shade \([0-9.]*\) ms (build \([0-9.]*\) ms.*/build \2 ms, shade \1 ms/p' |
        tr -d '\n'
    echo ", wall $(( (t1 - t0) / 1000000 )) ms"
}
mkdir -p "$tmp/pocl"
echo "cold:                          $(run)"
echo "warm:                          $(run)"
rm -rf "$tmp/pocl" && mkdir -p "$tmp/pocl"
echo "clshade cache only, PoCL cold: $(run)"
