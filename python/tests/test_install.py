# SPDX-License-Identifier: BSD-3-Clause
"""`cmake --install BUILD --component python --prefix P` gives a package that python3 imports from P alone."""

import os
import subprocess
import sys

import pytest


def test_installed_package_imports_and_extracts(tmp_path):
    build, cmake = os.environ.get("ROOMSCAN_BUILD_DIR"), os.environ.get("CMAKE_COMMAND", "cmake")
    if not build:
        pytest.skip("run through ctest (ROOMSCAN_BUILD_DIR names the build)")
    prefix = tmp_path / "prefix"
    done = subprocess.run([cmake, "--install", build, "--component", "python", "--prefix", str(prefix)],
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    site = prefix / os.environ["ROOMSCAN_PYTHON_INSTALL_DIR"]
    names = [p.name for p in (site / "roomscan").iterdir()]
    assert "__init__.py" in names and any(n.startswith("_roomscan") and n.endswith(".so") for n in names)
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["PYTHONPATH"] = str(site)
    code = ("import roomscan; r = roomscan.extract_planes(roomscan.simulate('hall', seed=2).cloud); "
            "print(roomscan.__file__); print(len(r.planes))")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    path, planes = done.stdout.split()
    assert path.startswith(str(site)) and int(planes) >= 5
