#!/usr/bin/env python3
"""Frame time against light count (log-log) from clshade-bench's JSON output (issue 11):

    build/clshade-bench --benchmark_filter='lights/' --benchmark_format=json \\
        --benchmark_out=lights.json --benchmark_out_format=json
    python3 scripts/plot_lights.py lights.json docs/images/lights_frame_time.png

Per light count: culled (the frame_ms counter: resolve, culling, shading, transfers), brute
force (frame_ms_full: the every-k-th-row run scaled to the whole frame), the tiled OpenMP peer
(frame_ms: its culling and shading, from a G-buffer) and, to compare with the peer like for like,
the culled frame's cull_ms + shade_ms. Needs matplotlib (Debian: python3-matplotlib).
"""
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

LABELS = {"culled": "clshade, clustered culling", "brute": "clshade, brute force",
          "peer_omp": "C++/OpenMP tiled peer (ISPC deferred style)",
          "culled_shading": "clshade, culling + shade kernel (no resolve)"}
COUNTER = {"culled": "frame_ms", "brute": "frame_ms_full", "peer_omp": "frame_ms"}


def lights_of(name):
    n = name.split("/")[1]
    return int(float(n[:-1]) * 1000) if n.endswith("k") else int(n)


def main():
    src, dst = sys.argv[1], sys.argv[2]
    runs = json.load(open(src))["benchmarks"]
    series = {}
    for r in runs:
        parts = r["name"].split("/")
        if len(parts) < 3 or parts[0] != "lights" or r.get("error_occurred"):
            continue
        impl = parts[2]
        if impl not in COUNTER or COUNTER[impl] not in r:
            continue
        series.setdefault(impl, []).append((lights_of(r["name"]), r[COUNTER[impl]] / 1000.0))
        if impl == "culled":  # what the peer's number covers: culling and shading, no resolve
            series.setdefault("culled_shading", []).append(
                (lights_of(r["name"]), (r["cull_ms"] + r["shade_ms"]) / 1000.0))
    fig, ax = plt.subplots(figsize=(7, 4.5), dpi=110)
    for impl in ("brute", "peer_omp", "culled", "culled_shading"):
        if impl not in series:
            continue
        pts = sorted(series[impl])
        ax.plot([p[0] for p in pts], [p[1] for p in pts], "o-", label=LABELS[impl])
        for x, y in pts:
            ax.annotate(f"{y:.2g} s", (x, y), textcoords="offset points", xytext=(4, 4),
                        fontsize=8)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("point and spot lights (examples/many_lights_*.json)")
    ax.set_ylabel("1920x1080 frame, seconds")
    ax.set_title("Frame time against light count")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(loc="upper left", fontsize=8)
    fig.tight_layout()
    fig.savefig(dst)
    print(f"{dst}: {', '.join(f'{k}: {len(v)} points' for k, v in series.items())}")


if __name__ == "__main__":
    main()
