# SPDX-License-Identifier: BSD-3-Clause
"""PlaneMap over a simulated path gives the poses and planes of `roomscan map` and the simulator's true poses."""

import json

import numpy as np
import pytest

import roomscan
from conftest import run_tool
from test_registration import tum_pose


def tum_poses(path):
    return [tum_pose(l) for l in path.read_text().splitlines() if l and not l.startswith("#")]


@pytest.fixture(scope="module")
def path_of_three(tool, tmp_path_factory):
    d = tmp_path_factory.mktemp("path3")
    run_tool(tool, "simulate", "--scene", "office", "--path", "3", "--seed", "6", "-o", d, "-q")
    return d, sorted(d.glob("sweep_*.pcd"))


def test_plane_map_gives_the_tools_map(tool, path_of_three, tmp_path):
    d, sweeps = path_of_three
    odometry = tum_poses(d / "odometry.tum")
    m = roomscan.PlaneMap()
    last = None
    results = []
    for k, path in enumerate(sweeps):
        guess = None if last is None else m.poses[-1]["pose"] @ np.linalg.inv(odometry[last]) @ odometry[k]
        result = m.add_sweep(roomscan.read_pcd(path), guess=guess)
        results.append(result)
        assert result["converged"], result["reason"]
        assert len(result["labels"]) == len(roomscan.read_pcd(path))
        last = k
    m.classify()
    out = tmp_path / "map"
    run_tool(tool, "map", *sweeps, "-o", out, "--odometry", d / "odometry.tum", "--classify", "-q")
    for ours, theirs in zip(m.poses, tum_poses(out / "poses.tum"), strict=True):
        np.testing.assert_allclose(ours["pose"], theirs, atol=1e-6)
    expected = json.loads((out / "map.json").read_text())
    assert [(p["id"], p["class"]) for p in m.planes] == [(p["id"], p["class"]) for p in expected["planes"]]
    # The final labels are the tool's labels files, point for point.
    for k, path in enumerate(sweeps):
        cloud = roomscan.read_pcd(path)
        final = m.final_labels(cloud, results[k]["labels"], results[k]["sweep"])
        written = np.loadtxt(out / "labels" / (path.stem + ".txt"), dtype=np.int32)
        np.testing.assert_array_equal(final, written)
    assert np.any(results[0]["labels"] != m.final_labels(roomscan.read_pcd(sweeps[0]), results[0]["labels"], 0))
    with pytest.raises(ValueError, match="labels has 2 entries for"):
        m.final_labels(roomscan.read_pcd(sweeps[0]), [1, 2], 0)
    truth = tum_poses(d / "poses_gt.tum")
    for ours, true in zip(m.poses, truth):
        np.testing.assert_allclose(ours["pose"][:3, 3], true[:3, 3], atol=0.01)
    saved = tmp_path / "saved.json"
    m.save(saved)
    again = roomscan.PlaneMap.load(saved)
    assert [p["id"] for p in again.planes] == [p["id"] for p in m.planes]


def test_plane_map_refuses_a_bad_guess_and_skips_what_it_cannot_register(path_of_three):
    _, sweeps = path_of_three
    m = roomscan.PlaneMap()
    with pytest.raises(ValueError, match=r"guess \(the .*\) must be a 4 x 4"):
        m.add_sweep(roomscan.read_pcd(sweeps[0]), guess=np.eye(2))
    assert m.add_sweep(roomscan.read_pcd(sweeps[0]))["converged"]
    few = np.array([[0, 0, 1], [0, 1, 1], [1, 0, 1]], np.float32)
    skipped = m.add_sweep(few)
    assert not skipped["converged"] and skipped["reason"] and len(m.poses) == 1
    with pytest.raises(OSError):
        roomscan.PlaneMap.load(path_of_three[0] / "missing.json")


def test_plane_map_takes_the_extraction_keywords(path_of_three):
    _, sweeps = path_of_three
    first = roomscan.read_pcd(sweeps[0])
    one, two = roomscan.PlaneMap(), roomscan.PlaneMap(threads=2)
    for m in (one, two):
        for path in sweeps:
            assert m.add_sweep(roomscan.read_pcd(path))["converged"]
    for a, b in zip(one.poses, two.poses, strict=True):
        np.testing.assert_array_equal(a["pose"], b["pose"])
    assert one.document()["planes"] == two.document()["planes"]
    # The keywords reach the extraction: no region is that large, so the sweep has no planes to register.
    nothing = roomscan.PlaneMap(min_cells=100000).add_sweep(first)
    assert not nothing["converged"] and nothing["planes"] == 0
    with pytest.raises(ValueError, match="cell_size"):
        roomscan.PlaneMap(cell_size=-1.0)
    with pytest.raises(ValueError, match="unknown parameter.*cell_sise"):
        roomscan.PlaneMap(cell_sise=0.1)
    with pytest.raises(ValueError, match="cell_size"):
        roomscan.PlaneMap.load(path_of_three[0] / "missing.json", cell_size=0.0)


def test_plane_map_keeps_cylinder_landmarks_with_shapes(tool, tmp_path):
    d = tmp_path / "objects"
    run_tool(tool, "simulate", "--scene", "objects", "--path", "4", "--seed", "3", "-o", d, "-q")
    sweeps = sorted(d.glob("sweep_*.pcd"))
    m = roomscan.PlaneMap(shapes=True, up=(0, 0, 1))
    odometry = tum_poses(d / "odometry.tum")
    cylinder_labels = []
    for k, path in enumerate(sweeps):
        guess = None if k == 0 else m.poses[-1]["pose"] @ np.linalg.inv(odometry[k - 1]) @ odometry[k]
        result = m.add_sweep(roomscan.read_pcd(path), guess=guess)
        assert result["converged"]
        cylinder_labels.append(result["cylinder_labels"])
    m.classify()
    out = tmp_path / "map"
    run_tool(tool, "map", *sweeps, "-o", out, "--odometry", d / "odometry.tum", "--classify", "--shapes", "-q")
    for path, ours in zip(sweeps, cylinder_labels):
        theirs = np.loadtxt(out / "labels" / f"{path.stem}.cylinders.txt", dtype=np.int32)
        np.testing.assert_array_equal(ours, theirs)
    assert set(np.concatenate(cylinder_labels)) == {-1, 0, 1, 2, 3, 4}
    expected = json.loads((out / "map.json").read_text())
    assert len(m.cylinders) == 5 and len(expected["cylinders"]) == 5
    for ours, theirs in zip(m.cylinders, expected["cylinders"]):  # (the guesses multiply in numpy here)
        assert (ours["id"], ours["sweeps"]) == (theirs["id"], theirs["sweeps"])
        np.testing.assert_allclose(ours["axis_point"] + [ours["radius"]], theirs["axis_point"] + [theirs["radius"]],
                                   atol=1e-6)
    assert m.cuboids and [c["planes"] for c in m.cuboids] == [c["planes"] for c in expected["cuboids"]]
    assert roomscan.PlaneMap().cylinders == []
