#!/usr/bin/env bash
# Tiled frames (docs/performance.md, "Frame size"): `clshade render` of one example at 1080p, 4K
# and 8K, with and without --aov, best of N runs: shade ms (the frame without its output: resolve,
# shade, transfers, compaction, scatter), write ms (encoding and writing that the shading did not
# hide) and peak RSS. Usage: bench/frame_scaling.sh [scene] [runs]   (from the repository root)
set -euo pipefail
scene=${1:-examples/showroom.json}
runs=${2:-3}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
printf "%-10s %-5s %10s %10s %10s %10s\n" size aov shade_ms write_ms wall_s rss_MiB
for size in "1920 1080" "3840 2160" "7680 4320"; do
  set -- $size
  for aov in "" "--aov"; do
    best_shade=""; best_write=""; best_wall=""; rss=0
    for ((i = 0; i < runs; i++)); do
      line=$( { /usr/bin/time -f "TIME %e %M" build/clshade render "$scene" -o "$out/f.exr" \
                $aov --width "$1" --height "$2"; } 2>&1 )
      shade=$(sed -n 's/.* shade \([0-9.]*\) ms.*/\1/p' <<<"$line")
      write=$(sed -n 's/.* write \([0-9.]*\) ms.*/\1/p' <<<"$line")
      wall=$(awk '/^TIME/ {print $2}' <<<"$line")
      kb=$(awk '/^TIME/ {print $3}' <<<"$line")
      if [ -z "$best_shade" ] || awk "BEGIN{exit !($shade < $best_shade)}"; then best_shade=$shade; fi
      if [ -z "$best_write" ] || awk "BEGIN{exit !($write < $best_write)}"; then best_write=$write; fi
      if [ -z "$best_wall" ] || awk "BEGIN{exit !($wall < $best_wall)}"; then best_wall=$wall; fi
      (( kb > rss )) && rss=$kb
    done
    printf "%-10s %-5s %10s %10s %10s %10d\n" "$1x$2" "${aov:+yes}" "$best_shade" "$best_write" \
      "$best_wall" $((rss / 1024))
  done
done
