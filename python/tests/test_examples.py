# SPDX-License-Identifier: BSD-3-Clause
"""The examples in python/examples run and print what they say (the README's five lines among them)."""

import importlib.util
import os
import re
import subprocess
import sys

import pytest

from conftest import SOURCE_DIR

EXAMPLES = SOURCE_DIR / "python" / "examples"


def run_example(name, *args):
    done = subprocess.run([sys.executable, str(EXAMPLES / name), *map(str, args)], capture_output=True, text=True,
                          env=dict(os.environ), timeout=60)
    return done


def test_readme_example_prints_classified_planes_and_a_high_score():
    done = run_example("readme_example.py")
    assert done.returncode == 0, done.stderr
    planes_line, f1_line = done.stdout.strip().splitlines()
    assert "'floor'" in planes_line and "'wall'" in planes_line
    assert float(f1_line.split()[1]) > 0.9


def test_extract_pcd_prints_one_line_per_plane(office_sweep):
    done = run_example("extract_pcd.py", office_sweep[0])
    assert done.returncode == 0, done.stderr
    header, *rows = done.stdout.strip().splitlines()
    count = int(re.search(r": (\d+) planes in", header).group(1))
    assert count == len(rows) >= 10 and any(row.endswith("floor") for row in rows)


def test_simulate_extract_score_scores_every_scene():
    done = run_example("simulate_extract_score.py")
    assert done.returncode == 0, done.stderr
    scores = [float(v) for v in re.findall(r"SegComp F1 ([0-9.]+)", done.stdout)]
    # office, corridor, hall at seed 1 (the README's tool F1 over 27 sweeps at 1 cm: 0.96 on average, 0.78 at worst)
    assert len(scores) == 3 and scores[0] >= 0.95 and min(scores) > 0.7


@pytest.mark.skipif(importlib.util.find_spec("open3d") is not None, reason="Open3D is installed: its viewer opens")
def test_open3d_example_without_open3d_says_what_it_needs(office_sweep):
    done = run_example("open3d_planes.py", office_sweep[0])
    assert done.returncode != 0 and "needs Open3D" in done.stderr
