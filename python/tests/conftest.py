# SPDX-License-Identifier: BSD-3-Clause
"""Shared fixtures: the tool (ROOMSCAN_TOOL, set by ctest), and sweeps simulated by it whose truth is known."""

import json
import os
import pathlib
import subprocess

import pytest

SOURCE_DIR = pathlib.Path(os.environ.get("ROOMSCAN_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))


@pytest.fixture(scope="session")
def tool():
    path = os.environ.get("ROOMSCAN_TOOL", str(SOURCE_DIR / "build-py" / "bin" / "roomscan"))
    if not os.access(path, os.X_OK):
        pytest.fail(f"the roomscan tool is not at {path} (ctest sets ROOMSCAN_TOOL)")
    return path


def run_tool(tool, *args):
    """Runs the tool; returns its stdout. Fails the test, with the tool's stderr, on a non-zero exit."""
    done = subprocess.run([tool, *map(str, args)], capture_output=True, text=True)
    assert done.returncode == 0, f"roomscan {' '.join(map(str, args))} failed: {done.stderr}"
    return done.stdout


def tool_planes(tool, pcd, out_json, *options):
    """The document of `roomscan extract PCD --planes OUT` (with options), as a dict."""
    run_tool(tool, "extract", pcd, "--planes", out_json, "-q", *options)
    return json.loads(pathlib.Path(out_json).read_text())


@pytest.fixture(scope="session")
def office_sweep(tool, tmp_path_factory):
    """A simulated office sweep (seed 3) as a PCD, with the tool's ground-truth labels."""
    d = tmp_path_factory.mktemp("office")
    pcd, gt = d / "office.pcd", d / "office.gt.txt"
    run_tool(tool, "simulate", "--scene", "office", "--seed", "3", "-o", pcd, "--gt-labels", gt, "-q")
    return pcd, gt


def without_timing(doc):
    """A planes document without what differs from run to run (the wall times)."""
    return {k: v for k, v in doc.items() if k != "timing_ms"}
