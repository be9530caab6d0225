#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# The main job on the built-in default scene, run by `make demo`: simulate the default office sweep, smooth
# it, extract and classify its planes, score them against the ground truth, render them, print the table.
set -euo pipefail
BUILD=${1:-build}
RS="$(pwd)/$BUILD/bin/roomscan"
OUT=demo
mkdir -p "$OUT"
start=$(date +%s%N)

echo "== 1. simulate the default office sweep (LMS200 on the tilt unit, 1 cm range noise)"
"$RS" simulate --scene office --seed 1 -o "$OUT/sweep.pcd" --gt-labels "$OUT/gt_labels.txt" \
  --gt-planes "$OUT/gt_planes.json" --record "$OUT/recording"
"$RS" info "$OUT/sweep.pcd"

echo
echo "== 2. smooth every scan line (window 5, edge-aware)"
"$RS" smooth "$OUT/sweep.pcd" -o "$OUT/sweep_smoothed.pcd"

echo
echo "== 3. extract and classify the planes"
"$RS" extract "$OUT/sweep_smoothed.pcd" --classify --planes "$OUT/planes.json" --labels "$OUT/labels.txt" \
  -o "$OUT/planes_labelled.pcd"

echo
echo "== 4. score against the simulator's ground truth (SegComp)"
"$RS" eval "$OUT/sweep_smoothed.pcd" --labels "$OUT/labels.txt" --gt "$OUT/gt_labels.txt"

echo
echo "== 5. render"
if [ -n "${DISPLAY:-}" ]; then
  "$RS" render "$OUT/sweep_smoothed.pcd" --planes "$OUT/planes.json" --labels "$OUT/labels.txt" \
    -o "$OUT/planes.png" --view iso --size 1280x960
else
  xvfb-run -a -s "-screen 0 1280x1024x24" "$RS" render "$OUT/sweep_smoothed.pcd" --planes "$OUT/planes.json" \
    --labels "$OUT/labels.txt" -o "$OUT/planes.png" --view iso --size 1280x960
fi

end=$(date +%s%N)
echo
echo "demo done in $(( (end - start) / 1000000 )) ms. Files:"
for f in sweep.pcd sweep_smoothed.pcd planes.json planes_labelled.pcd labels.txt planes.png recording; do
  echo "  $OUT/$f"
done
