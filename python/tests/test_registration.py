# SPDX-License-Identifier: BSD-3-Clause
"""register on two simulated stops gives the tool's pose and the simulator's true motion."""

import json

import numpy as np
import pytest

import roomscan
from conftest import run_tool


def tum_pose(line):
    """4 x 4 of a TUM line 'stamp tx ty tz qx qy qz qw'."""
    _, tx, ty, tz, qx, qy, qz, qw = map(float, line.split())
    x, y, z, w = qx, qy, qz, qw
    rotation = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                         [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                         [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
    pose = np.eye(4)
    pose[:3, :3], pose[:3, 3] = rotation, (tx, ty, tz)
    return pose


@pytest.fixture(scope="module")
def two_stops(tool, tmp_path_factory):
    d = tmp_path_factory.mktemp("path")
    run_tool(tool, "simulate", "--scene", "office", "--path", "2", "--seed", "4", "-o", d, "-q")
    lines = [l for l in (d / "poses_gt.tum").read_text().splitlines() if l and not l.startswith("#")]
    return d / "sweep_0001.pcd", d / "sweep_0000.pcd", tum_pose(lines[1])


def test_register_gives_the_tools_pose_and_the_true_motion(tool, two_stops, tmp_path):
    source_pcd, target_pcd, truth = two_stops
    source = roomscan.extract_planes(roomscan.read_pcd(source_pcd), outline="hull", classify=False)
    target = roomscan.extract_planes(roomscan.read_pcd(target_pcd), outline="hull", classify=False)
    result = roomscan.register(source, target)
    assert result["converged"], result["reason"]
    out = tmp_path / "reg.json"
    run_tool(tool, "register", source_pcd, target_pcd, "-o", out, "-q")
    expected = json.loads(out.read_text())
    np.testing.assert_allclose(result["pose"], np.array(expected["matrix"]), atol=1e-6)
    assert len(result["matched"]) >= 3
    np.testing.assert_allclose(result["pose"][:3, 3], truth[:3, 3], atol=0.01)  # within 1 cm of the truth
    cos = (np.trace(result["pose"][:3, :3].T @ truth[:3, :3]) - 1) / 2
    assert np.degrees(np.arccos(min(1.0, cos))) < 0.2
    with_guess = roomscan.register(source, target, guess=truth)
    assert with_guess["converged"]
    np.testing.assert_allclose(with_guess["pose"], result["pose"], atol=1e-3)


def test_register_refuses_bad_input(two_stops):
    source = roomscan.extract_planes(roomscan.read_pcd(two_stops[0]), outline="hull", classify=False)
    with pytest.raises(ValueError, match=r"guess \(the .*\) must be a 4 x 4"):
        roomscan.register(source, source, guess=np.eye(3))
    with pytest.raises(ValueError, match="rigid motion"):
        roomscan.register(source, source, guess=2 * np.eye(4))
    with pytest.raises(ValueError, match="must be an ExtractionResult"):
        roomscan.register(source, "planes.json")
    with pytest.raises(ValueError, match="max_tilt_deg"):
        roomscan.register(source, source, max_tilt_deg=-1)


def test_a_sweep_without_planes_does_not_converge_and_says_why(two_stops):
    source = roomscan.extract_planes(roomscan.read_pcd(two_stops[0]), outline="hull", classify=False)
    empty = roomscan.extract_planes(np.zeros((3, 3), np.float32) + [[0, 0, 1]])
    result = roomscan.register(empty, source)
    assert not result["converged"] and result["reason"]
    np.testing.assert_array_equal(result["pose"], np.eye(4))
