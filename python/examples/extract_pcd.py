#!/usr/bin/env python3
# SPDX-License-Identifier: BSD-3-Clause
"""Extracts and classifies the planes of a PCD file and prints them: python3 extract_pcd.py SWEEP.pcd"""

import sys

import roomscan


def main(path):
    result = roomscan.extract_planes(roomscan.read_pcd(path), up="auto")  # as `roomscan extract --classify`
    print(f"{path}: {len(result.planes)} planes in {result.timing_ms['total']:.1f} ms")
    for plane in result.planes:
        n = plane.normal
        print(f"  {plane['id']:3d}  ({n[0]:7.4f} {n[1]:7.4f} {n[2]:7.4f}) {plane.d:8.3f} m "
              f"{plane['points']:8d} points {plane.area:8.2f} m2  {plane.label}")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
