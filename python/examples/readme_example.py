# SPDX-License-Identifier: BSD-3-Clause
# The five lines of the README's Python section (a test runs them).
import roomscan
sweep = roomscan.simulate("office", seed=1)                  # a sweep of the simulated office, with its truth
result = roomscan.extract_planes(sweep.cloud)                # planes, classified; labels per point
print([(p["id"], p["class"], p["points"]) for p in result.planes])
print("F1", roomscan.segcomp(result.labels, sweep.truth)["f1"])
