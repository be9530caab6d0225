# SPDX-License-Identifier: BSD-3-Clause
"""read_pcd / write_pcd: fields by name, organized shape, VIEWPOINT, errors."""

import numpy as np
import pytest

import roomscan


def test_write_then_read_keeps_points_fields_shape_and_viewpoint(tmp_path):
    rng = np.random.default_rng(7)
    points = rng.uniform(-3, 3, (4, 5, 3)).astype(np.float32)
    points[1, 2] = np.nan  # a missing return stays in place
    intensity = rng.uniform(0, 1, 20).astype(np.float32)
    label = np.arange(20, dtype=np.uint32)
    normals = rng.uniform(-1, 1, (20, 3))
    path = tmp_path / "c.pcd"
    roomscan.write_pcd(path, points, viewpoint=(1, 2, 3), intensity=intensity, label=label, normal=normals)
    cloud = roomscan.read_pcd(path, keep_zero=True)
    assert cloud.shape == (4, 5) and cloud.organized and len(cloud) == 20
    np.testing.assert_array_equal(cloud.points, points.reshape(-1, 3))
    np.testing.assert_array_equal(cloud.viewpoint, [1, 2, 3])
    np.testing.assert_array_equal(cloud.orientation, [1, 0, 0, 0])
    assert cloud.fields == ["x", "y", "z", "intensity", "label", "normal"]
    np.testing.assert_array_equal(cloud.intensity, intensity)
    assert cloud["label"].dtype == np.uint32 and list(cloud["label"]) == list(range(20))
    np.testing.assert_array_equal(cloud["normal"], normals)


def test_points_are_a_read_only_view_of_the_cloud(tmp_path):
    path = tmp_path / "v.pcd"
    roomscan.write_pcd(path, np.ones((3, 3), np.float32))
    cloud = roomscan.read_pcd(path)
    view = cloud.points
    assert view.dtype == np.float32 and view.shape == (3, 3) and view.strides == (16, 4)
    assert not view.flags["WRITEABLE"]
    del cloud  # the view keeps the cloud alive
    np.testing.assert_array_equal(view, np.ones((3, 3)))


def test_zero_points_are_invalid_returns_unless_kept(tmp_path):
    path = tmp_path / "z.pcd"
    roomscan.write_pcd(path, np.array([[0, 0, 0], [1, 2, 3]], np.float32))
    assert np.isnan(roomscan.read_pcd(path).points[0]).all()
    np.testing.assert_array_equal(roomscan.read_pcd(path, keep_zero=True).points[0], [0, 0, 0])


def test_a_missing_file_is_an_os_error_naming_it(tmp_path):
    missing = tmp_path / "missing.pcd"
    with pytest.raises(OSError, match="missing.pcd"):
        roomscan.read_pcd(missing)


def test_a_file_that_is_no_cloud_is_a_value_error(tmp_path):
    bad = tmp_path / "bad.pcd"
    bad.write_text("VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 5\nHEIGHT 1\n"
                   "POINTS 5\nDATA ascii\n1 2 3\n")
    with pytest.raises(ValueError, match="bad.pcd"):
        roomscan.read_pcd(bad)


def test_an_unknown_field_names_the_fields_there_are(tmp_path):
    path = tmp_path / "f.pcd"
    roomscan.write_pcd(path, np.ones((2, 3), np.float32), intensity=np.ones(2, np.float32))
    cloud = roomscan.read_pcd(path)
    with pytest.raises(KeyError, match="x, y, z, intensity"):
        cloud["range"]
    with pytest.raises(AttributeError, match="range"):
        cloud.range


@pytest.mark.parametrize("fields, message", [
    ({"intensity": np.ones(3, np.float32)}, "one value \\(or one row\\) per point: 2 rows"),
    ({"flag": np.ones(2, np.complex64)}, "which PCD cannot store"),
    ({"x": np.ones(2, np.float32)}, "is given by points"),
])
def test_bad_fields_are_value_errors(tmp_path, fields, message):
    with pytest.raises(ValueError, match=message):
        roomscan.write_pcd(tmp_path / "b.pcd", np.ones((2, 3), np.float32), **fields)


def test_an_unwritable_path_is_an_os_error(tmp_path):
    with pytest.raises(OSError):
        roomscan.write_pcd(tmp_path / "no" / "such" / "dir.pcd", np.ones((2, 3), np.float32))
