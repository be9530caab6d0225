#!/usr/bin/env python3
# SPDX-License-Identifier: BSD-3-Clause
"""Simulates a sweep of each built-in scene, extracts its planes and scores them against the simulator's truth."""

import roomscan

for scene in ("office", "corridor", "hall"):
    sweep = roomscan.simulate(scene, seed=1, noise=0.01)
    result = roomscan.extract_planes(sweep.cloud)
    score = roomscan.segcomp(result.labels, sweep.truth, points=sweep.cloud)
    print(f"{scene:8s} {len(result.planes):3d} planes in {result.timing_ms['total']:6.1f} ms, SegComp F1 "
          f"{score['f1']:.2f} ({len(score['correct'])} of {score['ground_truth_regions']} true planes correct, "
          f"mean normal error {score['mean_angle_deg']:.2f} deg)")
