# SPDX-License-Identifier: BSD-3-Clause
"""simulate, smooth and segcomp against the tool; the known-answer score of a simulated sweep."""

import json

import numpy as np
import pytest

import roomscan
from conftest import run_tool


@pytest.fixture(scope="module")
def simulation():
    return roomscan.simulate("office", seed=3)


def test_simulate_gives_the_tools_sweep_and_truth(office_sweep, simulation):
    pcd, gt = office_sweep
    from_file = roomscan.read_pcd(pcd)
    assert simulation.shape == from_file.shape and simulation.shape[1] == 361  # LMS200: 361 beams per line
    np.testing.assert_array_equal(simulation.points, from_file.points)
    np.testing.assert_array_equal(simulation.viewpoint, from_file.viewpoint)
    np.testing.assert_array_equal(simulation.truth, np.loadtxt(gt, dtype=np.int32))
    assert set(simulation.cloud.fields) >= {"x", "y", "z", "range", "tilt", "beam", "line"}
    significant = [p for p in simulation.truth_planes if p["significant"]]
    assert {p["class"] for p in significant} >= {"floor", "ceiling", "wall"}


def test_simulate_is_seeded():
    a, b, c = (roomscan.simulate("corridor", seed=s, noise=0.02) for s in (5, 5, 6))
    np.testing.assert_array_equal(a.points, b.points)
    assert not np.array_equal(a.points, c.points, equal_nan=True)


def test_simulate_refuses_bad_input():
    with pytest.raises(ValueError, match="noise_sigma"):
        roomscan.simulate(noise=-1)
    with pytest.raises(ValueError, match="pose must be"):
        roomscan.simulate(pose=(1, 2))
    with pytest.raises(OSError):
        roomscan.simulate("no_such_scene.json")


def test_extraction_of_a_simulated_sweep_scores_like_the_tool(tool, office_sweep, simulation, tmp_path):
    result = roomscan.extract_planes(simulation.cloud)
    scores = roomscan.segcomp(result.labels, simulation.truth, points=simulation.cloud)
    labels = tmp_path / "labels.txt"
    np.savetxt(labels, result.labels, fmt="%d")
    expected = json.loads(run_tool(tool, "eval", office_sweep[0], "--labels", labels, "--gt", office_sweep[1],
                                   "--json"))
    assert scores["f1"] == pytest.approx(expected["f1"], abs=1e-12)
    assert scores["f1"] > 0.9  # the office sweep at 1 cm: nearly every true face found (README: F1 1.00)
    assert len(scores["correct"]) == len(expected["correct"])


def test_segcomp_of_the_truth_against_itself_is_perfect(simulation):
    scores = roomscan.segcomp(simulation.truth, simulation.truth)
    assert scores["f1"] == 1.0 and not scores["missed"] and not scores["noise"]
    assert len(scores["correct"]) == scores["ground_truth_regions"] > 5
    with pytest.raises(ValueError, match="differ in length"):
        roomscan.segcomp(simulation.truth[:-1], simulation.truth)
    with pytest.raises(ValueError, match="tolerance"):
        roomscan.segcomp(simulation.truth, simulation.truth, tolerance=0.3)


def test_smooth_matches_the_tool(tool, office_sweep, tmp_path):
    pcd = office_sweep[0]
    out = tmp_path / "smoothed.pcd"
    run_tool(tool, "smooth", pcd, "-o", out, "--window", "7")
    cloud = roomscan.read_pcd(pcd)
    smoothed = roomscan.smooth(cloud, window=7)
    expected = roomscan.read_pcd(out).points
    assert smoothed.shape == expected.shape
    np.testing.assert_array_equal(smoothed, expected)  # (the same filter on the same PointScan sweep)
    moved = np.linalg.norm(smoothed - cloud.points, axis=1)
    assert np.nanmax(moved) > 0.001  # it did smooth


def test_smooth_takes_organized_arrays_and_refuses_others(simulation):
    grid = np.ascontiguousarray(simulation.points).reshape(*simulation.shape, 3)
    smoothed = roomscan.smooth(grid, viewpoint=simulation.viewpoint)
    assert smoothed.shape == grid.shape
    np.testing.assert_array_equal(np.isnan(smoothed), np.isnan(grid))  # missing returns stay missing
    with pytest.raises(ValueError, match="organized sweep"):
        roomscan.smooth(simulation.points)
    with pytest.raises(ValueError, match="window"):
        roomscan.smooth(grid, window=4)
