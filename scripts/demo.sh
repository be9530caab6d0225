#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# The main job on the built-in default: run by `make demo`.
set -euo pipefail
BUILD=${1:-build}
RS="$BUILD/bin/roomscan"
echo "== roomscan info on the sample sweep in data/sample/"
"$RS" info data/sample/tiny_room.pcd
