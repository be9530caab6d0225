#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# The main job on the built-in default scene, run by `make demo`: simulate the default office sweep, smooth
# it, extract and classify its planes, score them against the ground truth, render them, print the table; then map a
# path of 8 stops, score its poses and labels against the truth and render the map.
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

echo
echo "== 6. map a path: 8 stops through the office, registered on their planes and fused into one plane map"
rm -rf "$OUT/path" "$OUT/map"
"$RS" simulate --scene office --path 8 --seed 6 -o "$OUT/path" -q
"$RS" map "$OUT"/path/sweep_*.pcd -o "$OUT/map" --odometry "$OUT/path/odometry.tum" --classify
# Each pose against the simulator's: the position error (its rms is the ATE) and the rotation angle between them.
awk 'NR == FNR { for (i = 2; i <= 8; ++i) gt[$1, i] = $i; next }
     { dx = $2 - gt[$1, 2]; dy = $3 - gt[$1, 3]; dz = $4 - gt[$1, 4]; e2 = dx * dx + dy * dy + dz * dz
       d = $5 * gt[$1, 5] + $6 * gt[$1, 6] + $7 * gt[$1, 7] + $8 * gt[$1, 8]; if (d < 0) d = -d; if (d > 1) d = 1
       deg = 2 * atan2(sqrt(1 - d * d), d) * 45 / atan2(1, 1); sum += e2; n += 1; if (deg > worst) worst = deg }
     END { printf "poses against the truth: %d sweeps, ATE %.2f mm, largest rotation error %.4f deg\n",
           n, 1000 * sqrt(sum / n), worst }' "$OUT/path/poses_gt.tum" "$OUT/map/poses.tum"
# The map's plane ids against each sweep's true faces (SegComp per sweep).
for k in 0 7; do
  echo "sweep $k, map plane ids against its ground truth:"
  "$RS" eval "$OUT/path/sweep_000$k.pcd" --labels "$OUT/map/labels/sweep_000$k.txt" \
    --gt "$OUT/path/sweep_000$k.gt_labels.txt"
done
render_args=("$OUT/map/map.pcd" --planes "$OUT/map/map.json" --color class --shape outline -o "$OUT/map.png" --view iso
  --size 1280x960)
if [ -n "${DISPLAY:-}" ]; then
  "$RS" render "${render_args[@]}"
else
  xvfb-run -a -s "-screen 0 1280x1024x24" "$RS" render "${render_args[@]}"
fi

end=$(date +%s%N)
echo
echo "demo done in $(( (end - start) / 1000000 )) ms. Files:"
for f in sweep.pcd sweep_smoothed.pcd planes.json planes_labelled.pcd labels.txt planes.png recording path map map.png; do
  echo "  $OUT/$f"
done
