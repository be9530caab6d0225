#!/usr/bin/env python3
# SPDX-License-Identifier: BSD-3-Clause
"""What the Python call costs over the C++ call: roomscan.extract_planes against the same C++ extraction run from
C++ (roomscan._roomscan._extract_repeatedly: the segmenter and classifier the binding calls, timed inside C++, so
neither the crossing into Python nor the array conversion nor the result's objects count), on simulated ~100k-point
sweeps, interleaved run by run in one process on one thread. Prints a table of medians.

    PYTHONPATH=build/python /usr/bin/python3 benchmarks/python_overhead.py [--runs 30] [--pin 0]
"""

import argparse
import os
import statistics
import time

import numpy as np

import roomscan
from roomscan import _roomscan as core


def parse_args():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--runs", type=int, default=30, help="runs per row and sweep (>= 20; default 30)")
    p.add_argument("--scenes", default="office,corridor,hall", help="simulated sweeps, seed 1, 1 cm noise")
    p.add_argument("--pin", type=int, default=None, help="pin the process to this CPU (steadier medians)")
    args = p.parse_args()
    if args.runs < 20:
        p.error("--runs must be >= 20")
    return args


def python_call(kind):
    """The Python side of a row: (what it is given, what it does with the result)."""
    def planes(result):
        return result.planes
    return {
        "Cloud (read_pcd)": (lambda sweep: sweep.cloud, None),
        "float32 (N, 3) array": (lambda sweep: np.ascontiguousarray(sweep.points), None),
        "float64 (N, 3) array": (lambda sweep: sweep.points.astype(np.float64), None),
        "Cloud, + result.planes": (lambda sweep: sweep.cloud, planes),
    }[kind]


def measure(sweep, kind, runs):
    """Per clock (wall, this thread's CPU time): the C++ and the Python times [ms] of each run, alternating run by
    run on the same input."""
    make_input, use = python_call(kind)
    points = make_input(sweep)
    viewpoint = None if isinstance(points, roomscan.Cloud) else sweep.viewpoint
    times = {"wall": ([], []), "cpu": ([], [])}
    roomscan.extract_planes(points, viewpoint)  # (warm: this thread's segmenter sizes its buffers)
    for _ in range(runs):
        wall, cpu = core._extract_repeatedly(points, viewpoint, {}, True, (0.0, 0.0, 1.0), 1)[0]
        times["wall"][0].append(wall)
        times["cpu"][0].append(cpu)
        t0, c0 = time.perf_counter(), time.thread_time()
        result = roomscan.extract_planes(points, viewpoint)
        if use:
            use(result)
        times["cpu"][1].append((time.thread_time() - c0) * 1e3)
        times["wall"][1].append((time.perf_counter() - t0) * 1e3)
    return times


def main():
    args = parse_args()
    if args.pin is not None:
        os.sched_setaffinity(0, {args.pin})
    sweeps = {scene: roomscan.simulate(scene, seed=1) for scene in args.scenes.split(",")}
    kinds = ["Cloud (read_pcd)", "float32 (N, 3) array", "float64 (N, 3) array", "Cloud, + result.planes"]
    print(f"extract_planes (classify=True, up=(0, 0, 1), 1 thread) against the same C++ work, median of {args.runs} "
          f"runs per sweep [ms]; wall time, and the CPU time of the calling thread (which other processes' load "
          f"hardly inflates)")
    print("| input | sweep | C++ wall | Python wall | overhead | C++ CPU | Python CPU | overhead |")
    print("|---|---|---:|---:|---:|---:|---:|---:|")
    totals = {kind: [0.0] * 4 for kind in kinds}
    for kind in kinds:
        for scene, sweep in sweeps.items():
            times = measure(sweep, kind, args.runs)
            medians = [statistics.median(times[clock][side]) for clock in ("wall", "cpu") for side in (0, 1)]
            totals[kind] = [t + m for t, m in zip(totals[kind], medians)]
            print(row(kind, f"{scene} ({len(sweep.truth)} points)", *medians))
    for kind, sums in totals.items():
        print(row(kind, "all three (sums)", *sums))

def row(kind, sweep, cpp_wall, py_wall, cpp_cpu, py_cpu):
    return (f"| {kind} | {sweep} | {cpp_wall:.2f} | {py_wall:.2f} | {100 * (py_wall / cpp_wall - 1):+.1f} % | "
            f"{cpp_cpu:.2f} | {py_cpu:.2f} | {100 * (py_cpu / cpp_cpu - 1):+.1f} % |")

if __name__ == "__main__":
    main()
