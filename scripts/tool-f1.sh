#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# SegComp F1 through the tool, as a user would run it: 3 scenes x 9 orientations (orientation 0 as simulated, then
# `--random-orientation K`), seeds 11..19, at the given noise. Prints the F1 of every sweep and their mean.
# Usage: scripts/tool-f1.sh [BUILD_DIR] [NOISE]   (defaults: build 0.01)
set -euo pipefail
build=${1:-build}
noise=${2:-0.01}
rs="$build/bin/roomscan"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
sum=0
count=0
for scene in office corridor hall; do
  line="$scene"
  for k in 0 1 2 3 4 5 6 7 8; do
    orientation=()
    if [ "$k" -gt 0 ]; then orientation=(--random-orientation "$k"); fi
    "$rs" simulate --scene "$scene" --seed $((k + 11)) --noise "$noise" "${orientation[@]}" \
      -o "$work/s.pcd" --gt-labels "$work/gt.txt" > /dev/null
    "$rs" extract "$work/s.pcd" --labels "$work/labels.txt" -q
    f1=$("$rs" eval "$work/s.pcd" --labels "$work/labels.txt" --gt "$work/gt.txt" --json |
      python3 -c 'import json, sys; print("%.3f" % json.load(sys.stdin)["f1"])')
    line="$line $f1"
    sum=$(python3 -c "print($sum + $f1)")
    count=$((count + 1))
  done
  echo "$line"
done
python3 -c "print('mean F1 over %d sweeps at noise $noise m: %.3f' % ($count, $sum / $count))"
