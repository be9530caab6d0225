# SPDX-License-Identifier: BSD-3-Clause
"""extract_planes against the tool on the same file, float32/float64/strided input, no copy, the GIL, help()."""

import inspect
import threading
import warnings

import numpy as np
import pytest

import roomscan
from conftest import SOURCE_DIR, run_tool, tool_planes, without_timing


@pytest.fixture(scope="module")
def cloud(office_sweep):
    return roomscan.read_pcd(office_sweep[0])


def tool_labels(tool, pcd, tmp_path, *options):
    out = tmp_path / "labels.txt"
    run_tool(tool, "extract", pcd, "--labels", out, "-q", *options)
    return np.loadtxt(out, dtype=np.int32)


def test_cloud_gives_the_tools_labels_and_document(tool, office_sweep, cloud, tmp_path):
    pcd = office_sweep[0]
    result = roomscan.extract_planes(cloud, up="auto")
    labels = tool_labels(tool, pcd, tmp_path, "--classify")
    assert len(result.planes) >= 10  # (a furnished office: floor, ceiling, walls, tables, cupboards, ...)
    np.testing.assert_array_equal(result.labels, labels)
    expected = tool_planes(tool, pcd, tmp_path / "planes.json", "--classify")
    assert without_timing(result.document()) == without_timing(expected)
    assert {p["class"] for p in result.planes} >= {"floor", "ceiling", "wall"}


def test_given_up_and_no_classification_match_the_tool(tool, office_sweep, cloud, tmp_path):
    pcd = office_sweep[0]
    given = roomscan.extract_planes(cloud)  # up=(0, 0, 1)
    assert without_timing(given.document()) == without_timing(
        tool_planes(tool, pcd, tmp_path / "given.json", "--classify", "--up", "0,0,1"))
    plain = roomscan.extract_planes(cloud, classify=False, cell_size=0.25, min_cells=4)
    assert without_timing(plain.document()) == without_timing(
        tool_planes(tool, pcd, tmp_path / "plain.json", "--cell-size", "0.25", "--min-cells", "4"))
    assert all(p["class"] == "unknown" for p in plain.planes)


def test_float32_float64_and_strided_arrays_give_the_tools_labels(tool, office_sweep, cloud, tmp_path):
    expected = tool_labels(tool, office_sweep[0], tmp_path)
    xyz32 = np.ascontiguousarray(cloud.points)
    for points in (xyz32, xyz32.astype(np.float64), cloud.points, xyz32.reshape(*cloud.shape, 3),
                   np.asfortranarray(xyz32)):
        result = roomscan.extract_planes(points, viewpoint=cloud.viewpoint, classify=False)
        np.testing.assert_array_equal(result.labels, expected)


def test_float32_c_contiguous_points_are_not_copied(cloud):
    xyz32 = np.ascontiguousarray(cloud.points)
    assert roomscan.extract_planes(xyz32)._core._input_address == xyz32.ctypes.data
    xyz64 = xyz32.astype(np.float64)  # (read in place too, rounded to float32 while copied into PCL's points)
    assert roomscan.extract_planes(xyz64)._core._input_address == xyz64.ctypes.data
    strided64 = np.asfortranarray(xyz64)
    assert roomscan.extract_planes(strided64)._core._input_address != strided64.ctypes.data
    view = cloud.points  # (16-byte rows: PCL's points, strided)
    assert not view.flags["C_CONTIGUOUS"]
    assert roomscan.extract_planes(view)._core._input_address != view.ctypes.data
    # A Cloud is extracted where it lies: its points view starts at the address the extraction read.
    assert roomscan.extract_planes(cloud)._core._input_address == view.ctypes.data


def test_planes_carry_geometry_and_indices(cloud):
    result = roomscan.extract_planes(cloud)
    for k, plane in enumerate(result.planes):
        assert plane["id"] == k
        assert plane.indices.dtype == np.int32 and len(plane.indices) == plane["points"]
        assert np.all(result.labels[plane.indices] == k)
        assert plane.normal.shape == (3,) and abs(np.linalg.norm(plane.normal) - 1) < 1e-5
        points = np.ascontiguousarray(cloud.points)[plane.indices]
        assert np.abs(points @ plane.normal - plane.d).mean() < 0.03  # inliers lie on the plane
        assert plane.rectangle.shape == (4, 3) and plane.outline.shape[1] == 3 and plane.area > 0
    assert np.count_nonzero(result.labels >= 0) == sum(p["points"] for p in result.planes)
    assert result.timing_ms["total"] > 0 and result.stats["finite_points"] == np.isfinite(cloud.points[:, 0]).sum()


@pytest.mark.parametrize("points, message", [
    (np.zeros((10, 2), np.float32), r"points must have shape \(N, 3\) or \(height, width, 3\), got \(10, 2\)"),
    (np.zeros(9, np.float32), r"got \(9,\)"),
    (np.zeros((0, 3), np.float32), "points is empty"),
    (np.full((50, 3), np.nan, np.float32), "points has no finite point: all 50 rows are NaN"),
    (np.array([[0, 0, 1], [1, np.nan, 2]], np.float32), r"points\[1\] = \(1, nan, 2\) is partly NaN"),
    (np.array([[0, 0, 1], [np.inf, 0, 2]], np.float64), r"points\[1\] = \(inf, 0, 2\) holds an infinity"),
    ("not points", "points must be an \\(N, 3\\) array of numbers"),
])
def test_bad_points_raise_value_error_naming_the_problem(points, message):
    with pytest.raises(ValueError, match=message):
        roomscan.extract_planes(points)


@pytest.mark.parametrize("kwargs, message", [
    ({"cell_size": -0.1}, r"cell_size = -0.1 is invalid: must be > 0 m"),
    ({"min_cells": "many"}, r"\"min_cells\" must be"),
    ({"cell_sise": 0.2}, r"unknown parameter\(s\) cell_sise"),
    ({"outline": "circle"}, r"circle"),
    ({"up": (0, 0, 0)}, "up must not be the zero vector"),
    ({"up": "down"}, "up must be \"auto\" or x, y, z"),
    ({"viewpoint": (1, 2)}, r"viewpoint must be three numbers"),
    ({"viewpoint": "auto"}, "needs a Cloud from read_pcd"),
])
def test_bad_parameters_raise_value_error_naming_the_field(kwargs, message):
    points = np.random.default_rng(1).uniform(-1, 1, (200, 3)).astype(np.float32)
    with pytest.raises(ValueError, match=message):
        roomscan.extract_planes(points, **kwargs)


def test_no_plane_in_a_few_points_is_an_empty_result():
    result = roomscan.extract_planes(np.array([[0, 0, 1], [0, 1, 1]], np.float32))
    assert len(result.planes) == 0 and list(result.labels) == [-1, -1]


def test_the_gil_is_released_while_cpp_extracts(cloud):
    # The main thread counts while the worker is inside extract_planes; with the GIL held by C++ it could not run
    # until the call returned.
    started = threading.Event()

    def work():
        started.set()
        roomscan.extract_planes(cloud)

    worker = threading.Thread(target=work)
    worker.start()
    started.wait()
    count = 0
    while worker.is_alive():
        count += 1
    worker.join()
    assert count > 10, f"the main thread ran {count} times during the extraction"


def test_help_is_a_manual_with_every_parameter_and_default():
    signature = inspect.signature(roomscan.extract_planes)
    doc = roomscan.extract_planes.__doc__
    assert len(roomscan.PARAMETERS) > 20
    for name, default in roomscan.PARAMETERS.items():
        assert signature.parameters[name].default == default
        assert f"{name} : " in doc and f"default {default!r}" in doc
    assert "cell_size : float, default 0.2 [m]" in doc
    assert signature.parameters["classify"].default is True
    assert signature.parameters["up"].default == (0.0, 0.0, 1.0)


def test_the_benchmarks_cpp_loop_runs_the_same_extraction(cloud):
    from roomscan import _roomscan as core
    ms = core._extract_repeatedly(cloud, None, {"cell_size": 0.25}, True, (0.0, 0.0, 1.0), 3)
    assert ms.shape == (3, 2) and (ms > 0).all()  # wall and CPU time per run
    with pytest.raises(ValueError, match="cell_size"):
        core._extract_repeatedly(cloud, None, {"cell_size": 0.0}, True, (0.0, 0.0, 1.0), 1)


def test_auto_up_warns_as_the_tool_does(tool, tmp_path):
    # An empty box room reads as a room about each of its axes: up stays unknown, and so do the classes.
    box = tmp_path / "box.pcd"
    run_tool(tool, "simulate", "--scene", SOURCE_DIR / "tests" / "apps" / "data" / "empty_box_scene.json", "-o", box,
             "-q")
    cloud = roomscan.read_pcd(box)
    with pytest.warns(RuntimeWarning, match=r"box.pcd': up is unknown \(two axes .*\(give up=\(x, y, z\)\)"):
        result = roomscan.extract_planes(cloud, up="auto")
    assert len(result.warnings) == 1 and result.warnings[0].startswith("up is unknown (two axes")
    assert {p["class"] for p in result.planes} == {"unknown"}
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # (a given up leaves nothing to warn of)
        given = roomscan.extract_planes(cloud, up=(0, 0, 1))
    assert given.warnings == [] and "floor" in {p["class"] for p in given.planes}
