# SPDX-License-Identifier: BSD-3-Clause
"""apps/python/batch_dask.py on a folder of simulated sweeps gives the tool's documents; a bad file is reported."""

import json
import os
import subprocess
import sys

import pytest

from conftest import SOURCE_DIR, run_tool, tool_planes, without_timing

SCRIPT = SOURCE_DIR / "apps" / "python" / "batch_dask.py"


def run_batch(*args):
    return subprocess.run([sys.executable, str(SCRIPT), *map(str, args)], capture_output=True, text=True,
                          env=dict(os.environ), timeout=100)


@pytest.fixture(scope="module")
def sweeps(tool, tmp_path_factory):
    """Three simulated sweeps (three scenes) in one folder, one of them in a subfolder."""
    d = tmp_path_factory.mktemp("sweeps")
    (d / "more").mkdir()
    paths = [d / "office.pcd", d / "corridor.pcd", d / "more" / "hall.pcd"]
    for path, seed in zip(paths, (11, 12, 13)):
        run_tool(tool, "simulate", "--scene", path.stem, "--seed", seed, "-o", path, "-q")
    return d, paths


def test_batch_writes_the_tools_documents(tool, sweeps, tmp_path):
    in_dir, paths = sweeps
    out = tmp_path / "out"
    done = run_batch(in_dir, "--out", out, "--workers", "2")
    assert done.returncode == 0, done.stderr
    assert sorted(p.name for p in out.iterdir()) == ["corridor.json", "hall.json", "office.json"]
    for path in paths:
        expected = tool_planes(tool, path, tmp_path / f"{path.stem}.tool.json", "--classify")
        got = json.loads((out / f"{path.stem}.json").read_text())
        assert len(got["planes"]) >= 5
        assert without_timing(got) == without_timing(expected)
        assert f"{path}: {len(got['planes'])} planes" in done.stderr  # the progress line
    assert "3 of 3 files extracted" in done.stderr


def test_batch_without_classes_and_with_a_parameter(tool, sweeps, tmp_path):
    in_dir, paths = sweeps
    out = tmp_path / "out"
    done = run_batch(in_dir / "more", "--out", out, "--workers", "1", "--no-classify", "--param", "cell_size=0.25")
    assert done.returncode == 0, done.stderr
    expected = tool_planes(tool, paths[2], tmp_path / "hall.tool.json", "--cell-size", "0.25")
    assert without_timing(json.loads((out / "hall.json").read_text())) == without_timing(expected)


def test_a_failing_file_is_reported_and_the_others_finish(sweeps, tmp_path):
    in_dir, paths = sweeps
    mixed = tmp_path / "mixed"
    mixed.mkdir()
    (mixed / "good.pcd").symlink_to(paths[0])
    (mixed / "broken.pcd").write_text("VERSION 0.7\nFIELDS x y z\nnonsense\n")
    out = tmp_path / "out"
    done = run_batch(mixed, "--out", out, "--workers", "2")
    assert done.returncode == 1
    assert "broken.pcd: error: " in done.stderr and "broken.pcd" in done.stderr.split("error: ", 1)[1]
    assert "1 of 2 files extracted" in done.stderr and "1 failed" in done.stderr
    assert (out / "good.json").exists() and not (out / "broken.json").exists()


def test_bad_arguments_exit_non_zero_with_a_message(sweeps, tmp_path):
    in_dir, _ = sweeps
    done = run_batch(in_dir, "--out", tmp_path / "o", "--param", "cell_sise=1")
    assert done.returncode == 2 and "unknown --param cell_sise" in done.stderr
    done = run_batch(tmp_path / "nowhere", "--out", tmp_path / "o")
    assert done.returncode == 2 and "is no folder" in done.stderr
    empty = tmp_path / "empty"
    empty.mkdir()
    done = run_batch(empty, "--out", tmp_path / "o")
    assert done.returncode == 2 and "no *.pcd under" in done.stderr


def test_batch_on_a_running_scheduler(tool, sweeps, tmp_path):
    # A cluster started elsewhere (here in this process: scheduler and one worker thread), reached by its address as
    # a cluster of many machines would be.
    from distributed import LocalCluster
    in_dir, paths = sweeps
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=False, protocol="tcp://", host="127.0.0.1",
                      dashboard_address=None) as cluster:
        out = tmp_path / "out"
        done = run_batch(in_dir / "more", "--out", out, "--scheduler", cluster.scheduler_address)
    assert done.returncode == 0, done.stderr
    expected = tool_planes(tool, paths[2], tmp_path / "hall.tool.json", "--classify")
    assert without_timing(json.loads((out / "hall.json").read_text())) == without_timing(expected)


def test_each_files_warnings_are_reported_as_the_tool_gives_them(tool, sweeps, tmp_path):
    # Two empty box rooms (up unknown: a warning each, the tool's) beside an office (nothing to warn of).
    in_dir, paths = sweeps
    boxes = tmp_path / "boxes"
    boxes.mkdir()
    (boxes / "office.pcd").symlink_to(paths[0])
    for name in ("box1.pcd", "box2.pcd"):
        run_tool(tool, "simulate", "--scene", SOURCE_DIR / "tests" / "apps" / "data" / "empty_box_scene.json",
                 "-o", boxes / name, "-q")
    done = run_batch(boxes, "--out", tmp_path / "out", "--workers", "2")
    assert done.returncode == 0, done.stderr
    tool_warning = subprocess.run([tool, "extract", boxes / "box1.pcd", "--classify", "--planes",
                                   tmp_path / "box1.json"], capture_output=True, text=True).stderr
    text = tool_warning.split("': ", 1)[1].strip()
    for name in ("box1.pcd", "box2.pcd"):
        assert f"{boxes / name}: warning: {text}" in done.stderr
    assert done.stderr.count("warning:") == 2
