#!/usr/bin/env python3
# SPDX-License-Identifier: BSD-3-Clause
"""Times `roomscan render` of one simulated office sweep with 1, 300 and 3000 planes (issue 18, item 10).

The plane lists are copies of the sweep's extracted planes, each copy moved along its normal by a few cm, so
that the picture and the labelling get many overlapping planes as in a cluttered scan. Usage:
  scripts/bench-render-planes.py [BUILD_DIR] [RUNS]   (BUILD_DIR default: build, RUNS default: 3)
Prints a Markdown table: the median wall time of RUNS runs per plane count and plane shape, with and without
--labels (without them, the render labels every point by its nearest plane).
"""
import copy
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time


def shifted(plane, offset, new_id):
    """The plane moved by offset [m] along its normal, under a new id."""
    p = copy.deepcopy(plane)
    n = p["normal"]

    def move(xyz):
        return [xyz[k] + offset * n[k] for k in range(3)]

    p["id"] = new_id
    p["d"] = p["d"] + offset
    p["centroid"] = move(p["centroid"])
    p["rectangle"] = [move(c) for c in p["rectangle"]]
    p["outline"] = [move(c) for c in p["outline"]]
    lo, hi = move(p["box"]["min"]), move(p["box"]["max"])
    p["box"] = {"min": [min(a, b) for a, b in zip(lo, hi)], "max": [max(a, b) for a, b in zip(lo, hi)]}
    return p


def plane_list(planes, count):
    """count planes: the originals, then copies moved by +-2 cm, +-4 cm, ... in turn."""
    out = []
    for i in range(count):
        base, copy_index = planes[i % len(planes)], i // len(planes)
        step = (copy_index + 1) // 2 * (1 if copy_index % 2 else -1)
        out.append(shifted(base, 0.02 * step, i))
    return out


def median_seconds(command, runs):
    times = []
    for _ in range(runs):
        start = time.perf_counter()
        subprocess.run(command, check=True, stdout=subprocess.DEVNULL)
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def main():
    build = sys.argv[1] if len(sys.argv) > 1 else "build"
    runs = int(sys.argv[2]) if len(sys.argv) > 2 else 3
    tool = os.path.join(os.path.abspath(build), "bin", "roomscan")
    work = tempfile.mkdtemp(prefix="roomscan-render-bench-")
    sweep, extracted, labels = (os.path.join(work, f) for f in ("sweep.pcd", "planes.json", "labels.txt"))
    subprocess.run([tool, "simulate", "--scene", "office", "--seed", "1", "-o", sweep], check=True,
                   stdout=subprocess.DEVNULL)
    subprocess.run([tool, "extract", sweep, "--classify", "--planes", extracted, "--labels", labels], check=True,
                   stdout=subprocess.DEVNULL)
    with open(extracted) as f:
        doc = json.load(f)
    print(f"sweep: office seed 1, {len(doc['planes'])} extracted planes; median of {runs} runs [s]")
    print("| planes | rectangle | outline | rectangle, --labels given |")
    print("|---|---|---|---|")
    for count in (1, 300, 3000):
        listed = dict(doc, planes=plane_list(doc["planes"], count))
        planes = os.path.join(work, f"planes_{count}.json")
        with open(planes, "w") as f:
            json.dump(listed, f)
        render = ["xvfb-run", "-a", tool, "render", sweep, "--planes", planes, "-o", os.path.join(work, "x.png")]
        cells = [median_seconds(render, runs), median_seconds(render + ["--shape", "outline"], runs)]
        # labels.txt belongs to the extracted planes; with any list it gives one label per point.
        cells.append(median_seconds(render + ["--labels", labels], runs))
        print(f"| {count} | " + " | ".join(f"{t:.2f}" for t in cells) + " |")
    print(f"(files in {work})")


if __name__ == "__main__":
    main()
