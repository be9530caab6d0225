// SPDX-License-Identifier: BSD-3-Clause
// What extract_planes returns (the Python class _ExtractionResult), shared with register.
#pragma once

#include <roomscan/plane.h>
#include <roomscan/segmentation/grid_plane_core.h>
#include <roomscan/segmentation/plane_classifier.h>
#include <roomscan/sensor_position.h>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace roomscan::python {

/** \brief One extraction: the planes (cloud frame, sorted by inliers), per-point labels, and what the planes
  * document of the tool needs. */
struct ExtractionResult
{
  std::string input;      ///< the file the points came from, "" for an array
  std::size_t points = 0; ///< of the cloud, NaN rows included
  GridPlaneParams params;
  GridPlaneTiming timing;
  GridPlaneStats stats;
  std::vector<Plane> planes;
  std::vector<int> labels; ///< per point: plane id, -1 = none
  SensorPosition sensor;
  bool classified = false;
  std::string up_source; ///< "given", "planes" or "viewpoint"
  PlaneClassifier::Info info;
  std::vector<std::string> warnings; ///< what `roomscan extract` warns of for up = "auto" (autoUpWarnings())
  std::uintptr_t input_address = 0;  ///< where the extraction read the points (tests check that none were copied)
};

} // namespace roomscan::python
