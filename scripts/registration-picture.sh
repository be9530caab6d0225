#!/bin/sh
# SPDX-License-Identifier: BSD-3-Clause
# The README's picture of the pcl_rooms pair aligned by the registration bench: room_scan1 and room_scan2 moved by
# roomscan's pose, merged, coloured by scan (`render --labels`: 0 = room_scan1, 1 = room_scan2), seen from above.
#   scripts/registration-picture.sh [BUILD_DIR] [DATA_DIR]
# BENCH=path/to/roomscan_bench takes the bench from another build (default BUILD_DIR/bin/roomscan_bench).
set -eu
build=${1:-build}
data=${2:-../shared/data}
bench=${BENCH:-$build/bin/roomscan_bench}
out=docs/registration
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
mkdir -p "$out"
"$bench" --registration --registration-pairs 0 --registration-data "$data" --registration-out "$tmp" |
  sed -n '/^pcl_rooms/,$p'
xvfb-run -a "$build/bin/roomscan" render "$tmp/pcl_rooms_aligned.pcd" --labels "$tmp/pcl_rooms_aligned.labels.txt" \
  --view top --size 960x720 --point-size 1 -o "$out/pcl_rooms_aligned.png" -q
