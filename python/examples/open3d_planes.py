#!/usr/bin/env python3
# SPDX-License-Identifier: BSD-3-Clause
"""roomscan's planes of an Open3D point cloud, shown as Open3D geometry: python3 open3d_planes.py CLOUD.pcd

The points go in through np.asarray(pcd.points) (float64, converted once); each plane comes back as a coloured
outline (LineSet) and its inliers coloured by class, for Open3D's viewer. Needs Open3D (pip install open3d; Debian
12 has no package of it).
"""

import sys

import numpy as np

import roomscan

CLASS_COLOURS = {"floor": (0.55, 0.35, 0.2), "ceiling": (0.6, 0.8, 1.0), "wall": (0.9, 0.85, 0.7),
                 "door": (0.6, 0.3, 0.1), "table": (0.2, 0.7, 0.3), "cupboard": (0.8, 0.4, 0.7),
                 "window": (0.2, 0.4, 0.9), "other": (0.6, 0.6, 0.6), "unknown": (0.3, 0.3, 0.3)}


def planes_of(pcd, viewpoint=(0.0, 0.0, 0.0)):
    """roomscan.extract_planes on an open3d.geometry.PointCloud."""
    return roomscan.extract_planes(np.asarray(pcd.points), viewpoint=viewpoint)


def as_geometry(o3d, pcd, result):
    """The planes' outlines as LineSets and the cloud coloured by each point's plane class (grey: no plane)."""
    colours = np.full((len(result.labels), 3), 0.8)
    geometry = []
    for plane in result.planes:
        colour = CLASS_COLOURS[plane.label]
        colours[plane.indices] = colour
        outline = plane.outline
        edges = [[k, (k + 1) % len(outline)] for k in range(len(outline))]
        lines = o3d.geometry.LineSet(o3d.utility.Vector3dVector(outline), o3d.utility.Vector2iVector(edges))
        lines.paint_uniform_color(colour)
        geometry.append(lines)
    coloured = o3d.geometry.PointCloud(pcd)
    coloured.colors = o3d.utility.Vector3dVector(colours)
    return [coloured] + geometry


def main(path):
    try:
        import open3d as o3d
    except ImportError:
        sys.exit("open3d_planes.py needs Open3D (pip install open3d); roomscan alone: see extract_pcd.py")
    pcd = o3d.io.read_point_cloud(path, remove_nan_points=True)
    result = planes_of(pcd, viewpoint=roomscan.read_pcd(path).viewpoint)
    print(f"{len(result.planes)} planes: " + ", ".join(f"{p['id']} {p.label}" for p in result.planes))
    o3d.visualization.draw_geometries(as_geometry(o3d, pcd, result), window_name="roomscan planes")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
