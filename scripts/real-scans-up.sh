#!/bin/sh
# SPDX-License-Identifier: BSD-3-Clause
# The README's table of `roomscan extract --classify` (default --up auto) on every scan in ../shared/data: the up it
# found, where from, how sure, and the number of floor, ceiling, wall and unknown planes.
#   scripts/real-scans-up.sh [BUILD_DIR] [DATA_DIR]
set -eu
build=${1:-build}
data=${2:-../shared/data}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
echo "| scan | up | from | confidence | floor | ceiling | wall | unknown |"
echo "|---|---|---|---|---|---|---|---|"
for f in "$data"/*/*.pcd; do
  name=$(basename "$(dirname "$f")")/$(basename "$f" .pcd)
  "$build/bin/roomscan" extract "$f" --classify --planes "$tmp/p.json" -q
  python3 - "$tmp/p.json" "$name" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
c = [p["class"] for p in d["planes"]]
up = ", ".join(f"{x:.2f}" for x in d["up"])
print(f"| {sys.argv[2]} | ({up}) | {d['up_source']} | {d.get('up_confidence', 1.0):.2f} | {c.count('floor')} | "
      f"{c.count('ceiling')} | {c.count('wall')} | {c.count('unknown')} |")
PY
done
