#!/usr/bin/env bash
# The sampled method's error against the exact integral as `samples` grows (docs/area_lights.md):
# examples/area_spheres.json with "method": "sampled" and each sample count, validate --json's
# approximations.area, at SIZE (default 320x90). Run from the repository root after the build.
set -euo pipefail
size="${1:-320x90}"
w="${size%x*}"; h="${size#*x}"
tmp="$(mktemp -d)"; trap 'rm -rf "$tmp"' EXIT
root="$(pwd)"
echo "| samples | points (rectangle) | mean rel | p99 rel |"
echo "| --- | --- | --- | --- |"
for n in 1 4 16 64 256 1024; do
  sed -e "s|\"radiance\": 2.5}|\"radiance\": 2.5, \"method\": \"sampled\", \"samples\": $n}|" \
      -e "s|\"models/|\"$root/examples/models/|" examples/area_spheres.json > "$tmp/s.json"
  build/clshade validate "$tmp/s.json" --json --width "$w" --height "$h" | python3 -c "
import json, sys, math
j = json.load(sys.stdin); a = j['approximations']['area']; k = max(1, round(math.sqrt($n)))
print('| %d | %d | %.2e | %.2e |' % ($n, k * k, a['mean_rel_err'], a['p99_rel_err']))"
done
