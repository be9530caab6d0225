#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Builds the libFuzzer targets with clang (ROOMSCAN_FUZZ=ON) and runs each for SECONDS; fails on any crash.
# Usage: scripts/run-fuzzers.sh BUILD_DIR SECONDS   (e.g. scripts/run-fuzzers.sh build-fuzz 60)
set -euo pipefail

if [[ $# -ne 2 ]]; then
  echo "usage: $0 BUILD_DIR SECONDS" >&2
  exit 2
fi
build_dir=$1
seconds=$2
source_dir=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
jobs=${ROOMSCAN_JOBS:-2}

cmake -S "$source_dir" -B "$build_dir" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ -DROOMSCAN_FUZZ=ON -DROOMSCAN_WERROR=ON \
  -DROOMSCAN_BUILD_TESTS=OFF -DROOMSCAN_BUILD_APPS=OFF -DROOMSCAN_BUILD_BENCHMARKS=OFF -DROOMSCAN_BUILD_RENDER=OFF
cmake --build "$build_dir" -j"$jobs" --target fuzz_lms2xx fuzz_tilt_can
build_dir=$(cd "$build_dir" && pwd)

status=0
for fuzzer in fuzz_lms2xx fuzz_tilt_can; do
  work="$build_dir/fuzz-work/$fuzzer"
  mkdir -p "$work/corpus"
  echo "== $fuzzer for ${seconds}s"
  # Crash inputs land in $work (crash-*, leak-*, timeout-*); the corpus persists between runs, seeded from
  # fuzz/seeds/<fuzzer> (read only).
  if ! (cd "$work" && "$build_dir/bin/$fuzzer" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
        -print_final_stats=1 corpus "$source_dir/fuzz/seeds/$fuzzer" 2>&1 | grep -v '# Uses:' | tail -n 12); then
    echo "!! $fuzzer failed; reproducer in $work" >&2
    status=1
  fi
done
exit $status
