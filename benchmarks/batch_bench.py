#!/usr/bin/env python3
# SPDX-License-Identifier: BSD-3-Clause
"""The Dask batch against the tool run file after file: simulated sweeps in a folder, `roomscan extract F --classify
--planes` on each one after another, and `batch_dask.py` over the folder with 2 workers, both as whole commands
(process start and imports included), alternating run by run. Prints a table of medians and the ratio.

    PYTHONPATH=build/python /usr/bin/python3 benchmarks/batch_bench.py [--runs 7] [--sweeps 20] [--tool build/bin/roomscan]
"""

import argparse
import os
import pathlib
import statistics
import subprocess
import sys
import tempfile
import time

HERE = pathlib.Path(__file__).resolve().parent
SCENES = ("office", "corridor", "hall")


def parse_args():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--runs", type=int, default=7, help="runs of each command (>= 3; default 7)")
    p.add_argument("--sweeps", type=int, default=20, help="simulated sweeps in the folder (default 20)")
    p.add_argument("--workers", type=int, default=2, help="batch_dask.py --workers (default 2)")
    p.add_argument("--tool", type=pathlib.Path, default=HERE.parent / "build" / "bin" / "roomscan")
    args = p.parse_args()
    if args.runs < 3 or args.sweeps < 1 or args.workers < 1:
        p.error("--runs must be >= 3, --sweeps and --workers >= 1")
    if not args.tool.is_file():
        p.error(f"no tool at '{args.tool}' (build first, or --tool)")
    return args


def simulate_folder(tool, count, folder):
    """count sweeps, the scenes in turn with seeds 1, 2, ... (office_1, corridor_1, hall_1, office_2, ...)."""
    for k in range(count):
        scene, seed = SCENES[k % len(SCENES)], k // len(SCENES) + 1
        subprocess.run([str(tool), "simulate", "--scene", scene, "--seed", str(seed), "-q",
                        "-o", str(folder / f"{scene}_{seed}.pcd")], check=True)
    return sorted(folder.glob("*.pcd"))


def timed(commands):
    """Wall time [s] of running the commands one after another; each must succeed."""
    t0 = time.perf_counter()
    for command in commands:
        subprocess.run(command, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.perf_counter() - t0


def main():
    args = parse_args()
    with tempfile.TemporaryDirectory(prefix="roomscan_batch_bench_") as tmp:
        tmp = pathlib.Path(tmp)
        (tmp / "in").mkdir()
        inputs = simulate_folder(args.tool, args.sweeps, tmp / "in")
        serial = [[str(args.tool), "extract", str(f), "--classify", "--planes", str(tmp / "tool" / (f.stem + ".json")),
                   "-q"] for f in inputs]
        batch = [[sys.executable, str(HERE.parent / "apps" / "python" / "batch_dask.py"), str(tmp / "in"),
                  "--out", str(tmp / "dask"), "--workers", str(args.workers)]]
        (tmp / "tool").mkdir()
        times = {"tool": [], "batch": []}
        timed(serial[:1] + batch)  # (warm: the page cache holds the files, the libraries and Python's modules)
        for _ in range(args.runs):
            times["tool"].append(timed(serial))
            times["batch"].append(timed(batch))
    tool, dask = statistics.median(times["tool"]), statistics.median(times["batch"])
    ratios = sorted(b / t for t, b in zip(times["tool"], times["batch"]))
    print(f"{args.sweeps} simulated sweeps, {args.runs} runs alternating, load average {os.getloadavg()[0]:.1f}\n")
    print("| what | median wall [s] | all runs [s] |\n|---|---:|---|")
    print(f"| `roomscan extract F --classify --planes ...`, file after file | {tool:.2f} | "
          + " ".join(f"{t:.2f}" for t in times["tool"]) + " |")
    print(f"| `batch_dask.py IN --out OUT --workers {args.workers}` | {dask:.2f} | "
          + " ".join(f"{t:.2f}" for t in times["batch"]) + " |")
    print(f"\nbatch / tool: {dask / tool:.2f} x (median of the medians); run by run {ratios[0]:.2f}-{ratios[-1]:.2f} x, "
          f"median {statistics.median(ratios):.2f} x")


if __name__ == "__main__":
    main()
