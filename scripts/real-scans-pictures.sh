#!/bin/sh
# SPDX-License-Identifier: BSD-3-Clause
# The README's pictures of real scans: `extract --classify` (defaults) and `render --color class` of three of the
# scans in ../shared/data, into docs/real_scans/.
#   scripts/real-scans-pictures.sh [BUILD_DIR] [DATA_DIR]
set -eu
build=${1:-build}
data=${2:-../shared/data}
out=docs/real_scans
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
mkdir -p "$out"
for spec in dlut/A617:iso kinect/office1:front pcl_rooms/room_scan1:top; do
  scan=${spec%%:*}
  view=${spec##*:}
  name=$(echo "$scan" | tr / _)
  "$build/bin/roomscan" extract "$data/$scan.pcd" --classify --planes "$tmp/$name.json" -q
  xvfb-run -a "$build/bin/roomscan" render "$data/$scan.pcd" --planes "$tmp/$name.json" --color class \
    --view "$view" --size 640x480 -o "$out/$name.png" -q
done
